#pragma once
/// Strict, typed reading of JSON documents. Every accessor names the key path and file in its
/// error; `finish()` rejects keys nobody read (typos in a scene file are errors, not silence).
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "util/error.h"

namespace plume::json {

using Json = nlohmann::json;

/// Parses a file; throws InputError naming the file and the parse position.
Json parseFile(const std::filesystem::path& path);

class Reader {
 public:
  Reader(const Json& value, std::string file, std::string path = "");

  const Json& raw() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  bool isObject() const { return value_->is_object(); }
  bool isArray() const { return value_->is_array(); }
  bool isString() const { return value_->is_string(); }
  bool isNumber() const { return value_->is_number(); }

  /// True when the object has `key` (does not mark it read).
  bool has(const std::string& key) const;
  /// The member `key`; throws when missing or when this is not an object.
  Reader at(const std::string& key) const;
  /// The member `key` if present.
  std::optional<Reader> find(const std::string& key) const;
  /// Array size; throws when this is not an array.
  std::size_t size() const;
  Reader operator[](std::size_t index) const;
  /// Object member names in document order (all marked read).
  std::vector<std::string> keys() const;

  double number() const;
  int integer() const;
  bool boolean() const;
  std::string string() const;
  glm::dvec2 vec2() const;
  glm::dvec3 vec3() const;
  /// A 4x4 matrix given as 4 rows of 4 numbers (row-major, translation in the last column).
  glm::dmat4 mat4RowMajor() const;
  std::vector<double> numbers() const;

  /// Value of `key`, or `fallback` when absent.
  double number(const std::string& key, double fallback) const;
  int integer(const std::string& key, int fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  glm::dvec3 vec3(const std::string& key, const glm::dvec3& fallback) const;

  /// Marks a member as read without looking at it (for keys handled elsewhere).
  void ignore(const std::string& key) const;
  /// Throws InputError listing every member of this object that was never read.
  void finish() const;

  /// Throws an InputError at this value's path.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  const Json* value_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_;
};

/// One of a fixed set of strings (an enum in a file); the error lists the allowed values.
int choose(const Reader& r, const std::vector<std::string>& allowed);

}  // namespace plume::json
