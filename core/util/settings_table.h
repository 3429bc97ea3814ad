#pragma once
/// One table per settings struct — key, member — from which the JSON form (metadata, hashing,
/// docs) and the command line's `--set key=value` overrides are both made, so the two cannot
/// drift apart. Keys are the members' snake_case names. Used by every stage's settings.
#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "util/error.h"
#include "util/json_reader.h"

namespace plume {

/// The values a numeric setting accepts: finite, from lo to hi, each end open or closed (±∞:
/// unbounded on that side). Switches (bool) have the default: any.
struct SettingRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;

  bool contains(double v) const {
    return std::isfinite(v) && (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
  /// "[0, 1]", "(0, 1]", "> 0", "≥ 0", "≤ 8", "any": for messages and the app's settings tables.
  std::string text() const {
    const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
    if (hasLo && hasHi) return fmt::format("{}{}, {}{}", loOpen ? "(" : "[", lo, hi, hiOpen ? ")" : "]");
    if (hasLo) return fmt::format("{} {}", loOpen ? ">" : "≥", lo);
    if (hasHi) return fmt::format("{} {}", hiOpen ? "<" : "≤", hi);
    return "any";
  }
};

/// [lo, hi], (lo, hi], [lo, hi), > lo, ≥ lo: the ranges the tables use.
constexpr SettingRange rangeClosed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr SettingRange rangeOpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr SettingRange rangeClosedOpen(double lo, double hi) { return {lo, hi, false, true}; }
constexpr SettingRange rangeOpen(double lo, double hi) { return {lo, hi, true, true}; }
constexpr SettingRange rangeAbove(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
constexpr SettingRange rangeAtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }

template <typename S>
struct SettingsField {
  const char* key;
  std::variant<int S::*, double S::*, bool S::*> member;
  SettingRange range = {};  ///< what validateRanges accepts (numbers only)
};

/// Throws InputError "`what` KEY = V is outside RANGE", keyed by `keyPrefix` + KEY, for the
/// first number of `s` outside its table range. The settings' validate() calls it (plus any
/// check between fields), so the table is the one statement of every range.
template <typename S>
void validateRanges(const S& s, const std::vector<SettingsField<S>>& fields, std::string_view what,
                    std::string_view keyPrefix = "") {
  for (const auto& f : fields)
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(s.*m)>;
          if constexpr (!std::is_same_v<T, bool>) {
            if (!f.range.contains(double(s.*m)))
              throw InputError(fmt::format("{} {} = {} is outside {}", what, f.key, s.*m, f.range.text()),
                               {.key = std::string(keyPrefix) + f.key});
          }
        },
        f.member);
}

/// Every field of `s` as a JSON object.
template <typename S>
json::Json settingsToJson(const S& s, const std::vector<SettingsField<S>>& fields) {
  json::Json j = json::Json::object();
  for (const auto& f : fields) std::visit([&](auto m) { j[f.key] = s.*m; }, f.member);
  return j;
}

/// Sets the field `key` of `s` from its text form (integers, numbers, true/false/1/0/on/off).
/// Returns false when the table has no such key; throws InputError naming the key for a
/// malformed value. Ranges are the struct's validate()'s business.
template <typename S>
inline bool setFromText(S& s, const std::vector<SettingsField<S>>& fields, std::string_view key, const std::string& text) {
  for (const auto& f : fields) {
    if (key != f.key) continue;
    auto bad = [&](const char* what) {
      throw InputError(fmt::format("setting {} = '{}' is not {}", key, text, what), {.key = std::string(key)});
    };
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, bool>) {
            if (text == "true" || text == "1" || text == "on")
              s.*m = true;
            else if (text == "false" || text == "0" || text == "off")
              s.*m = false;
            else
              bad("a boolean (true/false)");
          } else if constexpr (std::is_same_v<T, int>) {
            int v = 0;
            auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || end != text.data() + text.size()) bad("an integer");
            s.*m = v;
          } else {
            std::size_t used = 0;
            double v = 0.0;
            try {
              v = std::stod(text, &used);
            } catch (const std::exception&) {
              bad("a number");
            }
            if (used != text.size() || !std::isfinite(v)) bad("a finite number");
            s.*m = v;
          }
        },
        f.member);
    return true;
  }
  return false;
}


/// Sets every key of the JSON object `j` that the table knows (numbers, booleans); returns the
/// keys it did not know, for the caller to report with their path.
template <typename S>
std::vector<std::string> settingsFromJson(S& s, const std::vector<SettingsField<S>>& fields, const json::Json& j) {
  std::vector<std::string> unknown;
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& f : fields) {
      if (it.key() != f.key) continue;
      known = true;
      std::visit(
          [&](auto m) {
            using T = std::remove_reference_t<decltype(s.*m)>;
            const bool ok = std::is_same_v<T, bool> ? it.value().is_boolean() : it.value().is_number();
            if (!ok)
              throw InputError(fmt::format("setting {} must be {}", it.key(),
                                           std::is_same_v<T, bool> ? "true or false" : "a number"),
                               {.key = it.key()});
            s.*m = it.value().template get<T>();
          },
          f.member);
    }
    if (!known) unknown.push_back(it.key());
  }
  return unknown;
}

/// "a, b, c": the table's keys, for error messages.
template <typename S>
std::string settingsKeys(const std::vector<SettingsField<S>>& fields) {
  std::string keys;
  for (const auto& f : fields) keys += std::string(keys.empty() ? "" : ", ") + f.key;
  return keys;
}

}  // namespace plume
