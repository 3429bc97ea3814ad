#pragma once
/// The settings tables of the feature stage (util/settings_table.h): every member of
/// FeatureSettings, BasisSmoothingSettings and StandardizationSettings by snake_case key.
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "features/basis_fields.h"
#include "features/feature_settings.h"
#include "features/standardize.h"
#include "util/settings_table.h"

namespace plume::features {

using plume::SettingsField;

const std::vector<SettingsField<FeatureSettings>>& featureSettingsFields();
const std::vector<SettingsField<BasisSmoothingSettings>>& smoothingSettingsFields();
const std::vector<SettingsField<StandardizationSettings>>& standardizationSettingsFields();

/// Applies `key=value` to whichever of the three structs has the key. Throws InputError naming
/// the key when none has it (listing the known keys) or the value is malformed; the structs'
/// validate() then checks ranges.
void applySetting(FeatureSettings& features, BasisSmoothingSettings& smoothing,
                  StandardizationSettings& standardization, const std::string& assignment);

}  // namespace plume::features
