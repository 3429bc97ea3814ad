#include "ui/file_browser.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <system_error>

#include <fmt/format.h>
#include <imgui.h>

namespace plume::ui {
namespace stdfs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Listing, filtering, sorting and formatting.

namespace {

char lower(char c) {
  return char(std::tolower(static_cast<unsigned char>(c)));
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
bool isHidden(std::string_view name) {
  return !name.empty() && name[0] == '.';
}

std::string lowerCase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}

/// "cannot read /x: permission denied".
std::string readError(const stdfs::path& folder, const std::error_code& ec) {
  std::string why = ec.message();
  if (!why.empty()) why[0] = lower(why[0]);
  return fmt::format("cannot read {}: {}", folder.string(), why);
}

/// Compares the digit runs at a[i] and b[j] by value (leading zeros ignored), moving i and j past them.
int compareNumbers(std::string_view a, std::size_t& i, std::string_view b, std::size_t& j) {
  auto run = [](std::string_view s, std::size_t& k) {
    while (k + 1 < s.size() && s[k] == '0' && isDigit(s[k + 1])) ++k;
    const std::size_t start = k;
    while (k < s.size() && isDigit(s[k])) ++k;
    return s.substr(start, k - start);
  };
  const std::string_view x = run(a, i), y = run(b, j);
  if (x.size() != y.size()) return x.size() < y.size() ? -1 : 1;
  const int c = x.compare(y);
  return c < 0 ? -1 : c > 0 ? 1 : 0;
}

template <class T>
int threeWay(const T& a, const T& b) {
  return a < b ? -1 : b < a ? 1 : 0;
}

int compareBy(const FileEntry& a, const FileEntry& b, SortKey key) {
  switch (key) {
    case SortKey::Size: return threeWay(a.size, b.size);
    case SortKey::Modified: return threeWay(a.modified, b.modified);
    case SortKey::Kind: return naturalCompare(entryKind(a), entryKind(b));
    case SortKey::Name: return 0;
  }
  return 0;
}

std::time_t toTimeT(stdfs::file_time_type t) {
  return std::chrono::system_clock::to_time_t(std::chrono::file_clock::to_sys(t));
}

/// The caller's tag; a classifier that throws tags nothing (nothing throws out of the browser).
std::string classifyEntry(const FileClassifier& classify, const stdfs::path& path, bool isDir) {
  if (!classify) return {};
  try {
    return classify(path, isDir);
  } catch (const std::exception&) {
    return {};
  }
}

FileEntry entryOf(const stdfs::directory_entry& d, bool isDir, const ListOptions& o) {
  FileEntry e;
  e.name = d.path().filename().string();
  e.isDir = isDir;
  std::error_code ec;
  if (!isDir) {
    const std::uintmax_t size = d.file_size(ec);
    e.size = ec ? 0 : size;
  }
  const stdfs::file_time_type time = d.last_write_time(ec);
  if (!ec) e.modified = toTimeT(time);
  e.tag = classifyEntry(o.classify, d.path(), isDir);
  return e;
}

}  // namespace

Listing listFolder(const stdfs::path& folder, const ListOptions& o) {
  Listing out;
  std::error_code ec;
  stdfs::directory_iterator it(folder, ec);
  for (; !ec && it != stdfs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!o.showHidden && isHidden(name)) continue;
    std::error_code typeError;
    const bool isDir = it->is_directory(typeError);
    if (!isDir && !filterMatches(o.filter, name)) continue;
    out.entries.push_back(entryOf(*it, isDir, o));
  }
  if (ec) out.error = readError(folder, ec);
  sortEntries(out.entries, o.sort);
  return out;
}

bool filterMatches(const FileFilter& filter, std::string_view name) {
  if (filter.extensions.empty()) return true;
  const std::string n = lowerCase(name);
  return std::any_of(filter.extensions.begin(), filter.extensions.end(), [&](const std::string& extension) {
    const std::string e = extension.empty() || extension[0] == '.' ? lowerCase(extension) : "." + lowerCase(extension);
    return e.size() > 1 && n.size() > e.size() && n.ends_with(e);
  });
}

int naturalCompare(std::string_view a, std::string_view b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (isDigit(a[i]) && isDigit(b[j])) {
      if (const int c = compareNumbers(a, i, b, j)) return c;
      continue;
    }
    const char x = lower(a[i++]), y = lower(b[j++]);
    if (x != y) return static_cast<unsigned char>(x) < static_cast<unsigned char>(y) ? -1 : 1;
  }
  if (i < a.size() || j < b.size()) return i < a.size() ? 1 : -1;
  return threeWay(a, b);
}

void sortEntries(std::vector<FileEntry>& entries, SortOrder order) {
  std::sort(entries.begin(), entries.end(), [order](const FileEntry& a, const FileEntry& b) {
    if (a.isDir != b.isDir) return a.isDir;
    const int byKey = compareBy(a, b, order.key);
    if (byKey != 0) return order.descending ? byKey > 0 : byKey < 0;
    const int byName = naturalCompare(a.name, b.name);
    return order.key == SortKey::Name && order.descending ? byName > 0 : byName < 0;
  });
}

std::string entryKind(const FileEntry& entry) {
  if (!entry.tag.empty()) return entry.tag;
  if (entry.isDir) return "folder";
  const std::string extension = stdfs::path(entry.name).extension().string();
  return extension.size() > 1 ? lowerCase(extension.substr(1)) : "file";
}

std::string formatSize(std::uintmax_t bytes) {
  if (bytes < 1000) return fmt::format("{} B", bytes);
  constexpr const char* kUnits[] = {"KB", "MB", "GB", "TB", "PB", "EB"};
  double value = double(bytes) / 1000.0;
  int unit = 0;
  for (; value >= 999.5 && unit < 5; ++unit) value /= 1000.0;
  return value < 99.95 ? fmt::format("{:.1f} {}", value, kUnits[unit]) : fmt::format("{:.0f} {}", value, kUnits[unit]);
}

std::string formatDate(std::time_t time) {
  std::tm local{};
  if (time == 0 || !localtime_r(&time, &local)) return "";
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M", &local);
  return text;
}

// ---------------------------------------------------------------------------------------------
// Typed paths and completion.

std::string expandHome(const std::string& typed) {
  if (typed.empty() || typed[0] != '~' || (typed.size() > 1 && typed[1] != '/')) return typed;
  const char* home = std::getenv("HOME");
  return home && *home ? std::string(home) + typed.substr(1) : typed;
}

stdfs::path resolveTypedPath(const stdfs::path& folder, const std::string& typed) {
  stdfs::path p(expandHome(typed));
  if (p.is_relative()) p = folder / p;
  p = p.lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  return p;
}

namespace {

/// The names in `dir` starting with `prefix` (folders with a trailing '/'), in natural order.
std::vector<std::string> matchingNames(const stdfs::path& dir, const std::string& prefix, const FileFilter& filter,
                                       bool showHidden) {
  std::vector<std::string> names;
  std::error_code ec;
  for (stdfs::directory_iterator it(dir, ec); !ec && it != stdfs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(prefix) || (!showHidden && isHidden(name))) continue;
    std::error_code typeError;
    if (it->is_directory(typeError))
      names.push_back(name + "/");
    else if (filterMatches(filter, name))
      names.push_back(name);
  }
  std::sort(names.begin(), names.end(),
            [](const std::string& a, const std::string& b) { return naturalCompare(a, b) < 0; });
  return names;
}

/// The longest common prefix, cut at a UTF-8 character boundary.
std::string commonPrefix(const std::vector<std::string>& strings) {
  const std::string& first = strings.front();
  std::size_t n = first.size();
  for (const std::string& s : strings) {
    std::size_t k = 0;
    while (k < n && k < s.size() && s[k] == first[k]) ++k;
    n = k;
  }
  while (n > 0 && n < first.size() && (static_cast<unsigned char>(first[n]) & 0xC0) == 0x80) --n;
  return first.substr(0, n);
}

}  // namespace

Completion completePath(const std::string& typed, const stdfs::path& folder, const FileFilter& filter,
                        bool showHidden) {
  if (typed == "~") return {{"~/"}, "~/"};
  const std::size_t slash = typed.rfind('/');
  const std::string dirPart = slash == std::string::npos ? "" : typed.substr(0, slash + 1);
  const std::string namePart = typed.substr(dirPart.size());
  const stdfs::path dir = dirPart.empty() ? folder : resolveTypedPath(folder, dirPart);
  Completion c{.candidates = matchingNames(dir, namePart, filter, showHidden || isHidden(namePart)), .common = typed};
  for (std::string& candidate : c.candidates) candidate = dirPart + candidate;
  if (!c.candidates.empty()) c.common = commonPrefix(c.candidates);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Navigation.

namespace {

ListOptions listOptions(const FileBrowser& b) {
  return {.filter = browserFilter(b), .showHidden = b.showHidden, .sort = b.sort, .classify = b.classify};
}

bool hasSelection(const FileBrowser& b) {
  return b.selected >= 0 && b.selected < int(b.entries.size());
}

/// The field holds nothing or the selected entry's name: Enter acts on the selection.
bool typedIsSelection(const FileBrowser& b) {
  return hasSelection(b) && (b.typed.empty() || b.typed == b.entries[b.selected].name);
}

std::string selectedName(const FileBrowser& b) {
  return hasSelection(b) ? b.entries[b.selected].name : "";
}

void setTyped(FileBrowser& b, std::string text) {
  b.typed = std::move(text);
  b.typedChanged = true;
  b.completions.clear();
}

std::optional<stdfs::path> refuse(FileBrowser& b, std::string why) {
  b.error = std::move(why);
  return std::nullopt;
}

std::optional<stdfs::path> chosen(FileBrowser& b, stdfs::path path) {
  b.error.clear();
  return path;
}

/// Why `p` cannot be entered ("" when it can).
std::string folderProblem(const stdfs::path& p) {
  std::error_code ec;
  const stdfs::file_status status = stdfs::status(p, ec);
  if (status.type() == stdfs::file_type::not_found) return fmt::format("no such folder: {}", p.string());
  if (ec) return readError(p, ec);
  return stdfs::is_directory(status) ? "" : fmt::format("not a folder: {}", p.string());
}

/// The selected entry: a folder is entered when `enterFolders` (always in OpenFile mode), else chosen.
std::optional<stdfs::path> chooseEntry(FileBrowser& b, bool enterFolders) {
  const FileEntry& e = b.entries[b.selected];
  const stdfs::path path = b.folder / e.name;
  if (e.isDir && (enterFolders || b.mode == BrowseMode::OpenFile)) {
    browserNavigate(b, path);
    return std::nullopt;
  }
  return chosen(b, path);
}

/// The typed path, as the mode allows.
std::optional<stdfs::path> chooseTyped(FileBrowser& b) {
  const stdfs::path path = resolveTypedPath(b.folder, b.typed);
  std::error_code ec;
  if (b.mode == BrowseMode::Save) {
    if (!stdfs::is_directory(path.parent_path(), ec))
      return refuse(b, fmt::format("no such folder: {}", path.parent_path().string()));
    return chosen(b, path);
  }
  const stdfs::file_status status = stdfs::status(path, ec);
  if (!stdfs::exists(status)) return refuse(b, fmt::format("no such file or folder: {}", path.string()));
  if (stdfs::is_directory(status) && b.mode == BrowseMode::OpenFile) {
    browserNavigate(b, path);
    return std::nullopt;
  }
  return chosen(b, path);
}

}  // namespace

FileFilter browserFilter(const FileBrowser& b) {
  if (b.filter >= 0 && b.filter < int(b.filters.size())) return b.filters[b.filter];
  return {.name = "All files", .extensions = {}};
}

bool browserNavigate(FileBrowser& b, const stdfs::path& folder) {
  std::error_code ec;
  stdfs::path path = resolveTypedPath(b.folder, folder.string());
  if (path.is_relative()) path = stdfs::absolute(path, ec).lexically_normal();
  if (std::string why = folderProblem(path); !why.empty()) {
    b.error = std::move(why);
    return false;
  }
  Listing listing = listFolder(path, listOptions(b));
  b.folder = path;
  b.entries = std::move(listing.entries);
  b.error = std::move(listing.error);
  b.selected = -1;
  setTyped(b, "");
  b.focusField = b.scrollToSelected = true;
  return b.error.empty();
}

bool browserParent(FileBrowser& b) {
  const stdfs::path from = b.folder;
  if (!from.has_relative_path()) return false;
  browserNavigate(b, from.parent_path());
  browserSelectName(b, from.filename().string());
  return b.folder != from;
}

void browserRefresh(FileBrowser& b) {
  const std::string keep = selectedName(b);
  Listing listing = listFolder(b.folder, listOptions(b));
  b.entries = std::move(listing.entries);
  b.error = std::move(listing.error);
  b.places.clear();
  b.selected = -1;
  if (!keep.empty()) browserSelectName(b, keep);
}

void browserSort(FileBrowser& b, SortOrder order) {
  const std::string keep = selectedName(b);
  b.sort = order;
  sortEntries(b.entries, order);
  b.selected = -1;
  if (!keep.empty()) browserSelectName(b, keep);
}

void browserSelect(FileBrowser& b, int index) {
  if (index < 0 || index >= int(b.entries.size())) {
    b.selected = -1;
    return;
  }
  b.selected = index;
  setTyped(b, b.entries[index].name);
  b.scrollToSelected = true;
}

bool browserSelectName(FileBrowser& b, const std::string& name) {
  const auto it = std::find_if(b.entries.begin(), b.entries.end(), [&](const FileEntry& e) { return e.name == name; });
  if (it == b.entries.end()) return false;
  b.selected = int(it - b.entries.begin());
  b.scrollToSelected = true;
  return true;
}

void browserMoveSelection(FileBrowser& b, int delta) {
  if (b.entries.empty() || delta == 0) return;
  const long long last = (long long)b.entries.size() - 1;
  const long long target = hasSelection(b) ? (long long)b.selected + delta : delta > 0 ? delta - 1 : 0;
  b.selected = int(std::clamp(target, 0LL, last));
  if (!b.typed.empty()) setTyped(b, b.entries[b.selected].name);
  b.scrollToSelected = true;
}

std::optional<stdfs::path> browserActivate(FileBrowser& b) {
  if (typedIsSelection(b)) return chooseEntry(b, true);
  if (!b.typed.empty()) return chooseTyped(b);
  return std::nullopt;
}

std::optional<stdfs::path> browserChoose(FileBrowser& b) {
  if (typedIsSelection(b)) return chooseEntry(b, false);
  if (!b.typed.empty()) return chooseTyped(b);
  if (b.mode == BrowseMode::OpenFile) return refuse(b, "choose a file");
  return chosen(b, b.folder);
}

bool browserFollowTyped(FileBrowser& b) {
  if (b.typed.empty() || b.typed.back() != '/') return false;
  std::error_code ec;
  const stdfs::path path = resolveTypedPath(b.folder, b.typed);
  if (!stdfs::is_directory(path, ec)) return false;
  browserNavigate(b, path);
  return true;
}

bool browserComplete(FileBrowser& b) {
  Completion c = completePath(b.typed, b.folder, browserFilter(b), b.showHidden);
  const bool changed = c.common != b.typed;
  if (changed) {
    setTyped(b, c.common);
    b.selected = -1;
  }
  if (c.candidates.size() > 1) b.completions = std::move(c.candidates);
  return changed;
}

void browserOpenAt(FileBrowser& b, const std::string& start) {
  b.cancelled = false;
  b.error.clear();
  b.focusField = true;
  std::error_code ec;
  b.folder = stdfs::current_path(ec);
  if (ec) b.folder = "/";
  if (start.empty()) {
    browserNavigate(b, b.folder);
    return;
  }
  const stdfs::path path = resolveTypedPath(b.folder, start);
  if (stdfs::is_directory(path, ec) && (start.back() == '/' || b.mode != BrowseMode::Save)) {
    browserNavigate(b, path);
    return;
  }
  stdfs::path parent = path.parent_path();
  while (parent.has_relative_path() && !stdfs::is_directory(parent, ec)) parent = parent.parent_path();
  browserNavigate(b, parent);
  setTyped(b, path.lexically_relative(parent).string());
  if (b.mode != BrowseMode::Save) browserSelectName(b, b.typed);
}

// ---------------------------------------------------------------------------------------------
// Places.

namespace {

Place makePlace(std::string label, const stdfs::path& path, PlaceKind kind) {
  std::error_code ec;
  const bool exists = kind == PlaceKind::Project ? stdfs::exists(path, ec) : stdfs::is_directory(path, ec);
  return {.label = std::move(label), .path = path, .kind = kind, .exists = exists};
}

/// A recent place's label: its last name ("/" for the root).
Place recentPlace(const stdfs::path& cwd, const std::string& recent, PlaceKind kind) {
  const stdfs::path path = resolveTypedPath(cwd, recent);
  const std::string name = path.filename().string();
  return makePlace(name.empty() ? path.string() : name, path, kind);
}

}  // namespace

std::vector<Place> browserPlaces(const FileBrowserModel& model) {
  std::vector<Place> places;
  std::error_code ec;
  if (const char* home = std::getenv("HOME"); home && *home)
    places.push_back(makePlace("Home", home, PlaceKind::Fixed));
  stdfs::path cwd = stdfs::current_path(ec);
  if (!ec) places.push_back(makePlace("Working folder", cwd, PlaceKind::Fixed));
  if (ec) cwd = "/";
  places.push_back(makePlace("/ (root)", "/", PlaceKind::Fixed));
  for (const std::string& r : model.recentPlaces) places.push_back(recentPlace(cwd, r, PlaceKind::Recent));
  for (const std::string& r : model.recentProjects) places.push_back(recentPlace(cwd, r, PlaceKind::Project));
  return places;
}

void browserUpdatePlaces(FileBrowser& b, const FileBrowserModel& model) {
  if (!b.places.empty() && b.placesFrom == model) return;
  b.places = browserPlaces(model);
  b.placesFrom = model;
}

// ---------------------------------------------------------------------------------------------
// The panel.

namespace {

constexpr float kPlacesWidth = 170.0f;
constexpr float kMinBodyHeight = 300.0f;
constexpr int kFar = 1 << 30;  ///< a selection move to the first or last row
const ImVec4 kWarning(1.0f, 0.5f, 0.4f, 1.0f);

void tooltip(const char* text) {
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", text);
}

bool keyPressed(ImGuiKey key, bool repeat = true) {
  return ImGui::IsKeyPressed(ImGui::GetKeyIndex(key), repeat);
}

void keep(std::optional<stdfs::path>& into, std::optional<stdfs::path> path) {
  if (!into) into = std::move(path);
}

const char* placeHeading(PlaceKind kind) {
  switch (kind) {
    case PlaceKind::Fixed: return "Places";
    case PlaceKind::Recent: return "Recent places";
    case PlaceKind::Project: return "Recent projects";
  }
  return "";
}

std::string placeTip(const Place& p) {
  if (!p.exists) return fmt::format("{} is missing", p.path.string());
  if (p.kind == PlaceKind::Project)
    return fmt::format("show {} in its folder (double-click: choose it)", p.path.string());
  return fmt::format("go to {}", p.path.string());
}

std::optional<stdfs::path> goToPlace(FileBrowser& b, const Place& place, bool twice) {
  if (place.kind != PlaceKind::Project) {
    browserNavigate(b, place.path);
    return std::nullopt;
  }
  browserNavigate(b, place.path.parent_path());
  browserSelectName(b, place.path.filename().string());
  if (!twice || b.mode == BrowseMode::OpenFile) return std::nullopt;
  b.error.clear();
  return place.path;
}

/// The left column; a click goes to the place.
std::optional<stdfs::path> drawPlaces(FileBrowser& b, float height) {
  ImGui::BeginChild("##places", ImVec2(kPlacesWidth, height), true);
  std::optional<Place> clicked;
  bool twice = false;
  for (std::size_t i = 0; i < b.places.size(); ++i) {
    const Place& p = b.places[i];
    if (i == 0 || p.kind != b.places[i - 1].kind) {
      if (i > 0) ImGui::Separator();
      ImGui::TextDisabled("%s", placeHeading(p.kind));
    }
    ImGui::PushID(int(i));
    ImGui::BeginDisabled(!p.exists);
    if (ImGui::Selectable(p.label.c_str(), p.path == b.folder, ImGuiSelectableFlags_AllowDoubleClick)) {
      clicked = p;
      twice = ImGui::IsMouseDoubleClicked(0);
    }
    ImGui::EndDisabled();
    tooltip(placeTip(p).c_str());
    ImGui::PopID();
  }
  ImGui::EndChild();
  return clicked ? goToPlace(b, *clicked, twice) : std::nullopt;
}

/// The folders from the root to the current one.
std::vector<stdfs::path> folderSteps(const stdfs::path& folder) {
  std::vector<stdfs::path> steps;
  stdfs::path path;
  for (const stdfs::path& part : folder) {
    path /= part;
    if (!part.empty()) steps.push_back(path);
  }
  return steps;
}

/// The first of `steps` whose buttons, to the last, fit in `width`.
std::size_t firstFitting(const std::vector<std::string>& labels, float width) {
  const ImGuiStyle& style = ImGui::GetStyle();
  float used = ImGui::CalcTextSize("..").x + style.ItemSpacing.x;
  std::size_t first = labels.size();
  while (first > 0) {
    used += ImGui::CalcTextSize(labels[first - 1].c_str()).x + 2 * style.FramePadding.x + style.ItemSpacing.x;
    if (used > width && first < labels.size()) break;
    --first;
  }
  return first;
}

/// One button per folder of the path (as many of the last as fit); a click goes there.
void drawBreadcrumbs(FileBrowser& b) {
  const std::vector<stdfs::path> steps = folderSteps(b.folder);
  std::vector<std::string> labels;
  for (const stdfs::path& s : steps) labels.push_back(s.has_relative_path() ? s.filename().string() : "/");
  const std::size_t first = firstFitting(labels, ImGui::GetContentRegionAvail().x);
  if (first > 0) ImGui::TextDisabled("..");
  std::optional<stdfs::path> target;
  for (std::size_t i = first; i < steps.size(); ++i) {
    if (i > first || first > 0) ImGui::SameLine();
    ImGui::PushID(int(i));
    if (ImGui::Button(labels[i].c_str())) target = steps[i];
    tooltip(fmt::format("go to {}", steps[i].string()).c_str());
    ImGui::PopID();
  }
  if (target) browserNavigate(b, *target);
}

void drawPathBar(FileBrowser& b) {
  ImGui::BeginDisabled(!b.folder.has_relative_path());
  if (ImGui::Button("Up")) browserParent(b);
  ImGui::EndDisabled();
  tooltip("go to the parent folder (Backspace in an empty field)");
  ImGui::SameLine();
  if (ImGui::Button("Refresh")) browserRefresh(b);
  tooltip("list the folder again");
  ImGui::SameLine();
  drawBreadcrumbs(b);
}

void replaceText(ImGuiInputTextCallbackData* data, const std::string& text) {
  data->DeleteChars(0, data->BufTextLen);
  data->InsertChars(0, text.c_str());
  data->CursorPos = data->SelectionStart = data->SelectionEnd = data->BufTextLen;
}

/// Tab completes; a field changed from outside (selection, navigation) takes the new text.
int fieldCallback(ImGuiInputTextCallbackData* data) {
  FileBrowser& b = *static_cast<FileBrowser*>(data->UserData);
  if (data->EventFlag == ImGuiInputTextFlags_CallbackCompletion) {
    b.typed = data->Buf;
    browserComplete(b);
    b.typedChanged = true;
  }
  if (b.typedChanged) replaceText(data, b.typed);
  b.typedChanged = false;
  return 0;
}

const char* fieldTip(BrowseMode mode) {
  return mode == BrowseMode::Save
             ? "a new name, or a path (absolute, relative, ~/...). Tab completes; ending a folder's name with / "
               "goes there; Enter saves; Backspace in an empty field goes up"
             : "a name or a path (absolute, relative, ~/...). Tab completes; ending a folder's name with / goes "
               "there; Enter opens; Backspace in an empty field goes up";
}

struct FieldState {
  bool enter = false;     ///< Enter was pressed in the field
  bool active = false;    ///< the field has the keyboard
  bool wasEmpty = false;  ///< the field was empty before this frame's typing
};

/// The typed-path field over a char buffer (Debian's ImGui has no imgui_stdlib).
FieldState drawField(FileBrowser& b) {
  FieldState state{.wasEmpty = b.typed.empty()};
  char buffer[4096];
  std::snprintf(buffer, sizeof buffer, "%s", b.typed.c_str());
  const std::string before = b.typed;
  if (b.focusField) ImGui::SetKeyboardFocusHere();
  b.focusField = false;
  ImGui::SetNextItemWidth(-1);
  constexpr ImGuiInputTextFlags kFlags = ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_CallbackCompletion |
                                         ImGuiInputTextFlags_CallbackAlways;
  state.enter = ImGui::InputTextWithHint("##typed", "name or path (Tab completes)", buffer, sizeof buffer, kFlags,
                                         fieldCallback, &b);
  tooltip(fieldTip(b.mode));
  state.active = ImGui::IsItemActive();
  if (!state.active) b.typedChanged = false;
  if (before == buffer) return state;
  if (b.typed != buffer) setTyped(b, buffer);  // typed by hand (Tab has already set b.typed)
  b.typedChanged = false;
  b.selected = -1;
  b.error.clear();
  browserFollowTyped(b);
  return state;
}

/// A candidate's last name, keeping a folder's '/': "a/b/" -> "b/".
std::string_view lastName(std::string_view candidate) {
  const std::size_t end = candidate.ends_with('/') ? candidate.size() - 1 : candidate.size();
  const std::size_t slash = candidate.rfind('/', end == 0 ? 0 : end - 1);
  return slash == std::string_view::npos || end == 0 ? candidate : candidate.substr(slash + 1);
}

/// The last ambiguous Tab's candidates, on one line.
void drawCompletions(const FileBrowser& b) {
  if (b.completions.empty()) return;
  std::string line = fmt::format("{} matches:", b.completions.size());
  for (std::size_t i = 0; i < b.completions.size() && i < 8; ++i)
    line += fmt::format("  {}", lastName(b.completions[i]));
  if (b.completions.size() > 8) line += "  ..";
  ImGui::TextDisabled("%s", line.c_str());
}

void setupColumns(const FileBrowser& b) {
  auto flags = [&](SortKey key, ImGuiTableColumnFlags f) {
    if (b.sort.key != key) return f;
    return f | ImGuiTableColumnFlags_DefaultSort | (b.sort.descending ? ImGuiTableColumnFlags_PreferSortDescending : 0);
  };
  const float dateWidth = ImGui::CalcTextSize("2026-12-22 06:14").x;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("Name", flags(SortKey::Name, ImGuiTableColumnFlags_WidthStretch), 0.0f,
                          ImGuiID(SortKey::Name));
  ImGui::TableSetupColumn("Size", flags(SortKey::Size, ImGuiTableColumnFlags_WidthFixed),
                          ImGui::CalcTextSize("999.9 MB").x, ImGuiID(SortKey::Size));
  ImGui::TableSetupColumn("Modified", flags(SortKey::Modified, ImGuiTableColumnFlags_WidthFixed), dateWidth,
                          ImGuiID(SortKey::Modified));
  ImGui::TableSetupColumn("Kind", flags(SortKey::Kind, ImGuiTableColumnFlags_WidthFixed),
                          ImGui::CalcTextSize("project").x, ImGuiID(SortKey::Kind));
}

void drawHeaders() {
  constexpr const char* kTips[] = {
      "sort by name, folders first (click again to reverse)", "sort by size (click again to reverse)",
      "sort by modification date (click again to reverse)", "sort by kind (click again to reverse)"};
  ImGui::TableNextRow(ImGuiTableRowFlags_Headers);
  for (int c = 0; c < 4; ++c) {
    ImGui::TableSetColumnIndex(c);
    ImGui::TableHeader(ImGui::TableGetColumnName(c));
    tooltip(kTips[c]);
  }
}

/// A header click re-sorts the listing (kept in the browser, never per frame).
void applySortSpecs(FileBrowser& b) {
  ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs();
  if (!specs || !specs->SpecsDirty) return;
  specs->SpecsDirty = false;
  if (specs->SpecsCount < 1) return;
  const SortOrder order{.key = SortKey(specs->Specs[0].ColumnUserID),
                        .descending = specs->Specs[0].SortDirection == ImGuiSortDirection_Descending};
  if (order.key != b.sort.key || order.descending != b.sort.descending) browserSort(b, order);
}

struct RowClick {
  int row = -1;
  bool twice = false;
};

/// Scrolls the just-drawn row into view when it is not wholly visible.
void scrollRowIntoView() {
  const ImVec2 clipMin = ImGui::GetWindowDrawList()->GetClipRectMin();
  const ImVec2 clipMax = ImGui::GetWindowDrawList()->GetClipRectMax();
  if (ImGui::GetItemRectMin().y < clipMin.y || ImGui::GetItemRectMax().y > clipMax.y) ImGui::SetScrollHereY(0.5f);
}

void drawRow(const FileBrowser& b, int i, RowClick& click) {
  const FileEntry& e = b.entries[i];
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(0);
  ImGui::PushID(i);
  const std::string label = e.isDir ? e.name + "/" : e.name;
  constexpr ImGuiSelectableFlags kFlags = ImGuiSelectableFlags_SpanAllColumns | ImGuiSelectableFlags_AllowDoubleClick;
  if (ImGui::Selectable(label.c_str(), i == b.selected, kFlags)) click = {i, ImGui::IsMouseDoubleClicked(0)};
  if (b.scrollToSelected && i == b.selected) scrollRowIntoView();
  ImGui::PopID();
  ImGui::TableSetColumnIndex(1);
  if (!e.isDir) ImGui::TextUnformatted(formatSize(e.size).c_str());
  ImGui::TableSetColumnIndex(2);
  ImGui::TextUnformatted(formatDate(e.modified).c_str());
  ImGui::TableSetColumnIndex(3);
  ImGui::TextUnformatted(entryKind(e).c_str());
}

/// Only the visible rows are drawn (ImGuiListClipper), plus the selected one when it must scroll into view.
RowClick drawRows(FileBrowser& b) {
  RowClick click;
  if (b.scrollToSelected && b.selected < 0) ImGui::SetScrollY(0.0f);
  ImGuiListClipper clipper;
  clipper.Begin(int(b.entries.size()));
  if (b.scrollToSelected && hasSelection(b)) clipper.ForceDisplayRangeByIndices(b.selected, b.selected + 1);
  while (clipper.Step())
    for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) drawRow(b, i, click);
  b.scrollToSelected = false;
  return click;
}

/// The listing; a click selects (and fills the field), a double-click opens or chooses.
std::optional<stdfs::path> drawTable(FileBrowser& b, float height) {
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_Sortable | ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg |
                                     ImGuiTableFlags_Resizable | ImGuiTableFlags_BordersOuter |
                                     ImGuiTableFlags_BordersInnerV;
  if (!ImGui::BeginTable("##entries", 4, kFlags, ImVec2(0.0f, height))) return std::nullopt;
  setupColumns(b);
  applySortSpecs(b);
  drawHeaders();
  const RowClick click = drawRows(b);
  ImGui::EndTable();
  if (click.row < 0) return std::nullopt;
  browserSelect(b, click.row);
  b.focusField = true;  // the click came on release: typing goes on in the field
  return click.twice ? browserActivate(b) : std::nullopt;
}

std::string filterLabel(const FileFilter& f) {
  std::string label = f.name;
  if (!f.extensions.empty()) label += " (";
  for (std::size_t i = 0; i < f.extensions.size(); ++i) label += (i ? " " : "") + f.extensions[i];
  return f.extensions.empty() ? label : label + ")";
}

void drawFilterCombo(FileBrowser& b) {
  if (b.filters.empty()) return;
  ImGui::SetNextItemWidth(std::min(260.0f, ImGui::GetContentRegionAvail().x * 0.4f));
  const bool open = ImGui::BeginCombo("##filter", filterLabel(browserFilter(b)).c_str());
  tooltip("which files are listed (folders always are)");
  if (!open) return;
  for (int i = 0; i < int(b.filters.size()); ++i)
    if (ImGui::Selectable(filterLabel(b.filters[i]).c_str(), i == b.filter)) {
      b.filter = i;
      browserRefresh(b);
    }
  ImGui::EndCombo();
}

const char* chooseLabel(const FileBrowser& b) {
  if (!b.chooseLabel.empty()) return b.chooseLabel.c_str();
  return b.mode == BrowseMode::Save ? "Save" : "Open";
}

const char* chooseTip(BrowseMode mode) {
  switch (mode) {
    case BrowseMode::OpenFile: return "open the selected or typed file (Enter)";
    case BrowseMode::OpenAny:
      return "open the selected or typed file or folder; with none, the current folder (Enter opens a "
             "selected folder instead)";
    case BrowseMode::Save:
      return "save as the typed name in the current folder, or the selected entry; with none, the current "
             "folder (Enter)";
  }
  return "";
}

/// The filter, "show hidden", and the choose and Cancel buttons at the right.
std::optional<stdfs::path> drawFooter(FileBrowser& b) {
  std::optional<stdfs::path> chosenPath;
  drawFilterCombo(b);
  if (!b.filters.empty()) ImGui::SameLine();
  if (ImGui::Checkbox("show hidden", &b.showHidden)) browserRefresh(b);
  tooltip("list the names starting with '.'");
  const ImGuiStyle& style = ImGui::GetStyle();
  const float afterCheckbox = ImGui::GetItemRectMax().x - ImGui::GetWindowPos().x + style.ItemSpacing.x;
  const float buttons = ImGui::CalcTextSize(chooseLabel(b)).x + ImGui::CalcTextSize("Cancel").x +
                        4 * style.FramePadding.x + style.ItemSpacing.x;
  ImGui::SameLine(std::max(afterCheckbox, ImGui::GetWindowContentRegionMax().x - buttons));
  if (ImGui::Button(chooseLabel(b))) chosenPath = browserChoose(b);
  tooltip(chooseTip(b.mode));
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) b.cancelled = true;
  tooltip("close without choosing (Escape)");
  return chosenPath;
}

/// Up/Down, PageUp/PageDown move the selection; so do Home/End unless they edit typed text.
void moveKeys(FileBrowser& b, const FieldState& field, int pageRows) {
  int delta = 0;
  if (keyPressed(ImGuiKey_UpArrow)) delta = -1;
  if (keyPressed(ImGuiKey_DownArrow)) delta = 1;
  if (keyPressed(ImGuiKey_PageUp)) delta = -pageRows;
  if (keyPressed(ImGuiKey_PageDown)) delta = pageRows;
  if (!field.active || typedIsSelection(b) || b.typed.empty()) {
    if (keyPressed(ImGuiKey_Home)) delta = -kFar;
    if (keyPressed(ImGuiKey_End)) delta = kFar;
  }
  browserMoveSelection(b, delta);
}

std::optional<stdfs::path> handleKeys(FileBrowser& b, const FieldState& field, int pageRows) {
  if (!ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows)) return std::nullopt;
  if (ImGui::IsAnyItemActive() && !field.active) return std::nullopt;  // another widget has the keyboard
  if (keyPressed(ImGuiKey_Escape)) {
    b.cancelled = true;
    return std::nullopt;
  }
  if (field.enter || keyPressed(ImGuiKey_Enter) || keyPressed(ImGuiKey_KeyPadEnter)) {
    b.focusField = true;
    return browserActivate(b);
  }
  if (keyPressed(ImGuiKey_Backspace, false) && field.wasEmpty && b.typed.empty()) browserParent(b);
  moveKeys(b, field, pageRows);
  return std::nullopt;
}

/// The path bar, the field and the listing, `height` tall.
std::optional<stdfs::path> drawMain(FileBrowser& b, float height, FieldState& field, int& pageRows) {
  ImGui::BeginGroup();
  const float top = ImGui::GetCursorPosY();
  drawPathBar(b);
  field = drawField(b);
  drawCompletions(b);
  const float rowHeight = ImGui::GetTextLineHeight() + 2 * ImGui::GetStyle().CellPadding.y;
  const float tableHeight = std::max(height - (ImGui::GetCursorPosY() - top), 4 * rowHeight);
  pageRows = std::max(1, int(tableHeight / rowHeight) - 2);
  std::optional<stdfs::path> chosenPath = drawTable(b, tableHeight);
  ImGui::EndGroup();
  return chosenPath;
}

}  // namespace

std::optional<stdfs::path> drawFileBrowser(FileBrowser& b, const FileBrowserModel& model) {
  if (b.folder.empty()) browserOpenAt(b, "");
  browserUpdatePlaces(b, model);
  ImGui::PushID("file_browser");
  const float footer =
      ImGui::GetFrameHeightWithSpacing() + (b.error.empty() ? 0 : ImGui::GetTextLineHeightWithSpacing());
  const float body = std::max(ImGui::GetContentRegionAvail().y - footer, kMinBodyHeight);
  std::optional<stdfs::path> chosenPath = drawPlaces(b, body);
  ImGui::SameLine();
  FieldState field;
  int pageRows = 1;
  keep(chosenPath, drawMain(b, body, field, pageRows));
  if (!b.error.empty()) ImGui::TextColored(kWarning, "%s", b.error.c_str());
  keep(chosenPath, drawFooter(b));
  keep(chosenPath, handleKeys(b, field, pageRows));
  ImGui::PopID();
  return chosenPath;
}

}  // namespace plume::ui
