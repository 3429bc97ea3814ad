#pragma once
/// Strict, typed reading of JSON documents. Every accessor names the key path and file in its
/// error; `finish()` rejects keys nobody read (typos in a scene file are errors, not silence).
#include <cstdint>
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

/// A kind of JSON file and the most bytes one may have. Parsing holds the whole document (about
/// twelve times the text for arrays of numbers), so a file far larger than any real one of its
/// kind — a damaged or wrong file — is refused before it is read whole. The limits stand well
/// above real files (measured: scene files and Blender exports 5–40 KB, project manifests 5 KB,
/// styles with their training blobs 3–5 MB at 256²–1024²).
struct FileKind {
  const char* name;
  std::uint64_t maxBytes;
};
inline constexpr FileKind kSceneFile{"scene file", std::uint64_t(64) << 20};
inline constexpr FileKind kBlenderExport{"Blender data export", std::uint64_t(64) << 20};
inline constexpr FileKind kProjectFile{"project manifest", std::uint64_t(64) << 20};
inline constexpr FileKind kStyleFile{"style", std::uint64_t(1) << 30};
inline constexpr FileKind kAnnotationFile{"annotation file", std::uint64_t(64) << 20};
inline constexpr FileKind kReleaseCameraFile{"camera or light file", std::uint64_t(4) << 20};
inline constexpr FileKind kFeatureMetadata{"feature metadata", std::uint64_t(16) << 20};
inline constexpr FileKind kSettingsFile{"settings file", std::uint64_t(16) << 20};
inline constexpr FileKind kReplayFile{"replay file", std::uint64_t(64) << 20};

/// How much memory parsing a JSON text of `bytes` takes at most, for the memory budget.
constexpr std::uint64_t parseBytes(std::uint64_t bytes) { return 12 * bytes; }

/// Reads a file of `kind` as text, refusing one over the kind's limit or whose parse would not fit
/// the memory budget (InputError naming the file and both sizes) and one that holds binary data.
std::string readFileText(const std::filesystem::path& path, const FileKind& kind);

/// Parses a text (already read from `file`); throws InputError naming the file and the position.
Json parseText(const std::string& text, const std::filesystem::path& file);

/// readFileText then parseText.
Json parseFile(const std::filesystem::path& path, const FileKind& kind);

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
