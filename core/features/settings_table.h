#pragma once
/// One table per settings struct of the feature stage — key, member — from which the JSON form
/// (metadata, hashing, docs) and the command line's `--set key=value` overrides are both made,
/// so the two cannot drift apart. Keys are the members' snake_case names.
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "features/basis_fields.h"
#include "features/feature_settings.h"
#include "features/standardize.h"
#include "util/json_reader.h"

namespace plume::features {

template <typename S>
struct SettingsField {
  const char* key;
  std::variant<int S::*, double S::*, bool S::*> member;
};

const std::vector<SettingsField<FeatureSettings>>& featureSettingsFields();
const std::vector<SettingsField<BasisSmoothingSettings>>& smoothingSettingsFields();
const std::vector<SettingsField<StandardizationSettings>>& standardizationSettingsFields();

/// Every field of `s` as a JSON object.
template <typename S>
json::Json settingsToJson(const S& s, const std::vector<SettingsField<S>>& fields) {
  json::Json j = json::Json::object();
  for (const auto& f : fields) std::visit([&](auto m) { j[f.key] = s.*m; }, f.member);
  return j;
}

/// Sets the field `key` of `s` from its text form (integers, numbers, true/false/1/0). Returns
/// false when the table has no such key; throws InputError naming the key for a malformed value.
template <typename S>
bool setFromText(S& s, const std::vector<SettingsField<S>>& fields, std::string_view key, const std::string& text);

/// Applies `key=value` to whichever of the three structs has the key. Throws InputError naming
/// the key when none has it (listing the known keys) or the value is malformed; the structs'
/// validate() then checks ranges.
void applySetting(FeatureSettings& features, BasisSmoothingSettings& smoothing,
                  StandardizationSettings& standardization, const std::string& assignment);

}  // namespace plume::features
