#include "util/json_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include <fstream>
#include <sstream>

#include "util/memory_budget.h"

namespace plume::json {
namespace {

const char* typeName(const Json& j) {
  return j.type_name();
}

}  // namespace

std::string readFileText(const std::filesystem::path& path, const FileKind& kind) {
  const ErrorContext where{.file = path.string()};
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot open the {}", kind.name), where);
  // Read at most one byte over the limit: a fifo or a device has no size to ask for first.
  std::string text;
  char buffer[1 << 16];
  while (in && text.size() <= kind.maxBytes) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, std::size_t(in.gcount()));
  }
  if (text.size() > kind.maxBytes)
    throw InputError(fmt::format("a {} may have at most {}, this file has more — is it the right file?", kind.name,
                                 memory::formatBytes(kind.maxBytes)),
                     where);
  memory::require(parseBytes(text.size()), fmt::format("parsing this {} of {}", kind.name, memory::formatBytes(text.size())),
                  where);
  // A file of binary data: say so rather than echo its bytes.
  if (text.find('\0') != std::string::npos)
    throw InputError(fmt::format("not a JSON file: it holds binary data (a {} is expected)", kind.name), where);
  return text;
}

Json parseText(const std::string& text, const std::filesystem::path& file) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // syntax, and numbers beyond a double (1e999)
    throw InputError(fmt::format("not valid JSON: {}", tidyMessage(e.what(), 200)), {.file = file.string()});
  }
}

Json parseFile(const std::filesystem::path& path, const FileKind& kind) {
  return parseText(readFileText(path, kind), path);
}

Reader::Reader(const Json& value, std::string file, std::string path)
    : value_(&value),
      file_(std::move(file)),
      path_(std::move(path)),
      read_(std::make_shared<std::set<std::string>>()) {}

void Reader::fail(const std::string& message) const {
  throw InputError(message, {.file = file_, .key = path_.empty() ? "/" : path_});
}

bool Reader::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

Reader Reader::at(const std::string& key) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, found {}", typeName(*value_)));
  auto it = value_->find(key);
  if (it == value_->end()) fail(fmt::format("missing required key '{}'", key));
  read_->insert(key);
  return Reader(*it, file_, path_ + "/" + key);
}

std::optional<Reader> Reader::find(const std::string& key) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, found {}", typeName(*value_)));
  auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  read_->insert(key);
  return Reader(*it, file_, path_ + "/" + key);
}

std::size_t Reader::size() const {
  if (!value_->is_array()) fail(fmt::format("expected an array, found {}", typeName(*value_)));
  return value_->size();
}

Reader Reader::operator[](std::size_t index) const {
  if (index >= size()) fail(fmt::format("index {} out of range (size {})", index, size()));
  return Reader((*value_)[index], file_, fmt::format("{}/{}", path_, index));
}

std::vector<std::string> Reader::keys() const {
  if (!value_->is_object()) fail(fmt::format("expected an object, found {}", typeName(*value_)));
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    out.push_back(it.key());
    read_->insert(it.key());
  }
  return out;
}

double Reader::number() const {
  if (!value_->is_number()) fail(fmt::format("expected a number, found {}", typeName(*value_)));
  return value_->get<double>();
}

int Reader::integer() const {
  constexpr double lo = double(std::numeric_limits<int>::min()), hi = double(std::numeric_limits<int>::max());
  auto outOfRange = [&](const std::string& text) {
    fail(fmt::format("the integer {} is out of range (at most {} in magnitude)", text, std::numeric_limits<int>::max()));
  };
  if (value_->is_number_unsigned()) {
    const std::uint64_t u = value_->get<std::uint64_t>();
    if (u > std::uint64_t(std::numeric_limits<int>::max())) outOfRange(std::to_string(u));
    return int(u);
  }
  if (value_->is_number_integer()) {
    const std::int64_t v = value_->get<std::int64_t>();
    if (v < std::int64_t(std::numeric_limits<int>::min()) || v > std::int64_t(std::numeric_limits<int>::max()))
      outOfRange(std::to_string(v));
    return int(v);
  }
  if (value_->is_number_float()) {
    const double d = value_->get<double>();
    if (std::isfinite(d) && d == std::floor(d)) {
      if (d < lo || d > hi) outOfRange(fmt::format("{}", d));
      return int(d);
    }
  }
  const std::string shown = value_->is_string() || value_->is_number() ? value_->dump() : typeName(*value_);
  fail(fmt::format("expected an integer, found {}", shown.size() > 40 ? shown.substr(0, 40) + "…" : shown));
}

bool Reader::boolean() const {
  if (!value_->is_boolean()) fail(fmt::format("expected true or false, found {}", typeName(*value_)));
  return value_->get<bool>();
}

std::string Reader::string() const {
  if (!value_->is_string()) fail(fmt::format("expected a string, found {}", typeName(*value_)));
  return value_->get<std::string>();
}

std::vector<double> Reader::numbers() const {
  std::vector<double> out;
  for (std::size_t i = 0; i < size(); ++i) out.push_back((*this)[i].number());
  return out;
}

glm::dvec2 Reader::vec2() const {
  if (!value_->is_array() || value_->size() != 2) fail("expected an array of 2 numbers");
  return {(*this)[0].number(), (*this)[1].number()};
}

glm::dvec3 Reader::vec3() const {
  if (!value_->is_array() || value_->size() != 3) fail("expected an array of 3 numbers");
  return {(*this)[0].number(), (*this)[1].number(), (*this)[2].number()};
}

glm::dmat4 Reader::mat4RowMajor() const {
  if (!value_->is_array() || value_->size() != 4) fail("expected a 4x4 matrix (4 rows of 4 numbers)");
  glm::dmat4 m(1.0);
  for (int row = 0; row < 4; ++row) {
    Reader r = (*this)[row];
    if (!r.raw().is_array() || r.raw().size() != 4) r.fail("expected a row of 4 numbers");
    for (int col = 0; col < 4; ++col) m[col][row] = r[col].number();  // glm is column-major
  }
  return m;
}

double Reader::number(const std::string& key, double fallback) const {
  auto r = find(key);
  return r ? r->number() : fallback;
}
int Reader::integer(const std::string& key, int fallback) const {
  auto r = find(key);
  return r ? r->integer() : fallback;
}
bool Reader::boolean(const std::string& key, bool fallback) const {
  auto r = find(key);
  return r ? r->boolean() : fallback;
}
std::string Reader::string(const std::string& key, const std::string& fallback) const {
  auto r = find(key);
  return r ? r->string() : fallback;
}
glm::dvec3 Reader::vec3(const std::string& key, const glm::dvec3& fallback) const {
  auto r = find(key);
  return r ? r->vec3() : fallback;
}

void Reader::ignore(const std::string& key) const {
  read_->insert(key);
}

void Reader::finish() const {
  if (!value_->is_object()) return;
  std::string unknown;
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    if (!read_->count(it.key())) {
      unknown += unknown.empty() ? "" : ", ";
      unknown += "'" + path_ + "/" + it.key() + "'";
    }
  }
  if (!unknown.empty()) fail(fmt::format("unknown key(s) {}", unknown));
}

int choose(const Reader& r, const std::vector<std::string>& allowed) {
  std::string s = r.string();
  for (std::size_t i = 0; i < allowed.size(); ++i)
    if (allowed[i] == s) return int(i);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "'" : ", '") + a + "'";
  r.fail(fmt::format("'{}' is not one of {}", s, list));
}

}  // namespace plume::json
