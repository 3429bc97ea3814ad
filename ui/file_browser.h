#pragma once
/// The in-app file browser (Dear ImGui 1.86 has none), for the Open, Save as, New project, Import
/// and Export dialogs. Two halves:
///  - plain data and pure functions: a folder's listing (folders first, natural case-insensitive
///    order, or by size, date or kind), extension filters, typed-path completion, sizes and dates
///    as text, and the navigation a `FileBrowser` goes through (into a folder, up, selection
///    moves, Enter). Tests drive these directly on a temporary folder.
///  - `drawFileBrowser`, a panel drawn inside the caller's current window or modal: places on the
///    left; the path bar, the typed-path field and the listing table on the right; the filter,
///    "show hidden" and the Open/Save and Cancel buttons at the bottom.
/// The folder is listed once per navigation or refresh, never per frame, and drawn through
/// ImGuiListClipper, so folders of tens of thousands of entries stay responsive. Problems
/// (an unreadable folder, a missing file) become `FileBrowser::error`; nothing throws out of it.
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace plume::ui {

/// One entry of a folder.
struct FileEntry {
  std::string name;          ///< the file name, no folder
  bool isDir = false;        ///< a folder, or a link to one
  std::uintmax_t size = 0;   ///< bytes; 0 for folders and when unknown
  std::time_t modified = 0;  ///< seconds since the epoch; 0 when unknown
  std::string tag;           ///< the classifier's short kind ("project", "scene"); "" none
};

/// A named extension filter. Folders always pass it.
struct FileFilter {
  std::string name;                     ///< shown in the combo, e.g. "Pictures"
  std::vector<std::string> extensions;  ///< with the dot, any case: ".png", ".tar.gz"; empty = every file
};

/// The caller's short tag for an entry (full path, whether it is a folder): "project", "scene"… or "".
using FileClassifier = std::function<std::string(const std::filesystem::path&, bool isDir)>;

enum class SortKey { Name, Size, Modified, Kind };

/// Folders always come first; within folders and within files, by `key` then by name.
struct SortOrder {
  SortKey key = SortKey::Name;
  bool descending = false;
};

struct ListOptions {
  FileFilter filter;        ///< files that do not match it are left out
  bool showHidden = false;  ///< list names starting with '.'
  SortOrder sort;
  FileClassifier classify;  ///< fills FileEntry::tag; may be empty
};

/// A folder's entries, and why it could not be read ("" when it could).
struct Listing {
  std::vector<FileEntry> entries;
  std::string error;  ///< e.g. "cannot read /x: permission denied"
};

/// Lists `folder` (never throws). Entries that cannot be examined are kept with size and date 0.
Listing listFolder(const std::filesystem::path& folder, const ListOptions& options);

/// Whether a file called `name` passes `filter` (extension compared case-insensitively).
bool filterMatches(const FileFilter& filter, std::string_view name);

/// Natural, case-insensitive order: "frame_2" < "frame_10" < "Frame_11". Ties (names that differ
/// only in case or leading zeros) fall back to byte order, so the order is total. <0, 0 or >0.
int naturalCompare(std::string_view a, std::string_view b);

/// Sorts folders first, then by `order` (ties by natural name order, ascending).
void sortEntries(std::vector<FileEntry>& entries, SortOrder order);

/// What the Kind column shows: the tag, else "folder", else the extension ("png"), else "file".
std::string entryKind(const FileEntry& entry);

/// "512 B", "1.2 KB", "45.6 MB", "123 GB" (powers of 1000).
std::string formatSize(std::uintmax_t bytes);

/// Local time as "2026-12-22 06:14"; "" for 0 (unknown).
std::string formatDate(std::time_t time);

/// `~` or `~/…` with $HOME put in its place; anything else unchanged.
std::string expandHome(const std::string& typed);

/// The absolute path a typed string names: `~` expanded, relative to `folder`, made lexically
/// normal, without a trailing '/'.
std::filesystem::path resolveTypedPath(const std::filesystem::path& folder, const std::string& typed);

/// Completions of a typed path (as the field would hold them: the typed folder part kept as typed,
/// `~` included; folders end in '/'), in natural order, and their longest common prefix.
struct Completion {
  std::vector<std::string> candidates;
  std::string common;  ///< what Tab puts in the field; `typed` itself when nothing matches
};

/// Completes `typed` (relative to `folder` unless absolute or `~`): the folders and the files
/// passing `filter` in the typed folder whose names start with the typed last part (case-sensitive).
/// Hidden names only when `showHidden` or the typed part starts with '.'. A missing folder gives
/// no candidates.
Completion completePath(const std::string& typed, const std::filesystem::path& folder, const FileFilter& filter,
                        bool showHidden);

/// What the dialog asks for.
enum class BrowseMode {
  OpenFile,  ///< an existing file (Import a layer)
  OpenAny,   ///< an existing file or folder (Open a project, a scene file or a scene folder)
  Save,      ///< a path that need not exist yet, in an existing folder (Save as, New project, Export)
};

/// Which group of the left column a place belongs to.
enum class PlaceKind {
  Fixed,    ///< Home, the working folder, the root
  Recent,   ///< a recent place: clicking goes there
  Project,  ///< a recent project: clicking shows its folder with it selected; double-click chooses it
};

/// A place in the left column.
struct Place {
  std::string label;
  std::filesystem::path path;  ///< absolute
  PlaceKind kind = PlaceKind::Fixed;
  bool exists = true;  ///< a missing recent place is shown disabled
};

/// What the browser needs from the app; the app keeps and persists these lists.
struct FileBrowserModel {
  std::vector<std::string> recentPlaces;    ///< folders, newest first
  std::vector<std::string> recentProjects;  ///< project folders, newest first
  bool operator==(const FileBrowserModel&) const = default;
};

/// The browser's state: what the panel edits. Seed it with `browserOpenAt`.
struct FileBrowser {
  BrowseMode mode = BrowseMode::OpenAny;
  std::string chooseLabel;          ///< the choose button; "" = "Open" or "Save" by mode
  std::vector<FileFilter> filters;  ///< the filter combo; empty = every file
  int filter = 0;                   ///< index into filters
  bool showHidden = false;
  SortOrder sort;
  FileClassifier classify;  ///< the caller's tags (Kind column); may be empty

  std::filesystem::path folder;          ///< absolute, lexically normal
  std::vector<FileEntry> entries;        ///< folder's listing, filtered and sorted
  int selected = -1;                     ///< index into entries, -1 none
  std::string typed;                     ///< the path field
  std::vector<std::string> completions;  ///< the last ambiguous Tab's candidates
  std::string error;                     ///< shown in the warning colour; "" none
  bool cancelled = false;                ///< Escape or Cancel: the caller closes; browserOpenAt resets it

  // Panel bookkeeping (set by the functions above, read by the panel):
  bool focusField = true;         ///< give the field keyboard focus next frame
  bool typedChanged = false;      ///< typed changed outside the field: push it into the active field
  bool scrollToSelected = false;  ///< bring the selected row into view next frame
  std::vector<Place> places;      ///< cached by browserUpdatePlaces
  FileBrowserModel placesFrom;    ///< the model `places` was made from
};

/// The filter in use (an "every file" filter when there are none).
FileFilter browserFilter(const FileBrowser& browser);

/// Seeds the browser from an existing or intended path: an existing folder opens there with an
/// empty field (in Save mode too, when `start` ends in '/'); anything else opens its nearest
/// existing parent with the rest of the path typed (and, outside Save mode, selected). "" opens
/// the working folder. Clears error and cancelled.
void browserOpenAt(FileBrowser& browser, const std::string& start);

/// Goes to `folder` (relative to the current one, `~` expanded) and lists it; the field is
/// cleared and nothing is selected. Not a folder: stays, sets error, returns false. An unreadable
/// folder is entered with an empty listing and the error set (returns false).
bool browserNavigate(FileBrowser& browser, const std::filesystem::path& folder);

/// Goes to the parent folder, selecting the folder it came from. False at the root.
bool browserParent(FileBrowser& browser);

/// Lists the current folder again (after a filter, hidden or sort change), keeping the selection
/// by name.
void browserRefresh(FileBrowser& browser);

/// Re-sorts the listing by `order`, keeping the selection.
void browserSort(FileBrowser& browser, SortOrder order);

/// Selects entries[index] and puts its name in the field (a click). -1 clears the selection.
void browserSelect(FileBrowser& browser, int index);

/// Selects the entry called `name` without touching the field (so Enter acts on it); false when
/// there is none.
bool browserSelectName(FileBrowser& browser, const std::string& name);

/// Moves the selection by `delta` rows, clamped to the listing (from no selection: the first row
/// for Up, row delta-1 for Down). A non-empty field follows the selection.
void browserMoveSelection(FileBrowser& browser, int delta);

/// Enter (and double-click): a selected folder is entered; a selected file is chosen; else the
/// typed path is chosen as the mode allows (OpenFile: an existing folder typed is entered;
/// Open*: it must exist; Save: its folder must exist). Returns the chosen path; refusals set error.
std::optional<std::filesystem::path> browserActivate(FileBrowser& browser);

/// The Open/Save button: like Enter, except that a selected folder is chosen rather than entered
/// (OpenAny, Save), and with nothing selected or typed the current folder is chosen.
std::optional<std::filesystem::path> browserChoose(FileBrowser& browser);

/// After the field changed: a typed path ending in '/' that names an existing folder is entered.
bool browserFollowTyped(FileBrowser& browser);

/// Applies Tab: the field becomes the completions' common prefix; an ambiguous Tab keeps the
/// candidates in browser.completions. Returns true when the field changed.
bool browserComplete(FileBrowser& browser);

/// The left column: Home, the working folder, the root, then the model's recent places and
/// projects, each marked missing or not.
std::vector<Place> browserPlaces(const FileBrowserModel& model);

/// Recomputes browser.places when the model's lists changed (or places is empty).
void browserUpdatePlaces(FileBrowser& browser, const FileBrowserModel& model);

/// Draws the browser in the current window (give it a size: the body takes the height left, at
/// least 300 px) and handles its keys while that window is focused and no other widget of it has
/// the keyboard: Up/Down, PageUp/PageDown, Home/End move the selection; Enter opens or chooses;
/// Tab completes; Backspace in an empty field goes up; Escape cancels. Returns the chosen path on
/// the frame it is chosen; sets browser.cancelled on Escape or Cancel.
std::optional<std::filesystem::path> drawFileBrowser(FileBrowser& browser, const FileBrowserModel& model);

}  // namespace plume::ui
