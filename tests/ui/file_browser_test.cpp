// The file browser over a temporary folder made for each test: listing order (folders first,
// natural, case-insensitive), hidden entries, extension filters, sizes and dates, sorting both
// ways, typed-path completion, navigation and choosing in each mode, an unreadable folder, a
// 10,000-entry folder, and the panel built window-less in a modal, driven by simulated keys and
// typed characters.
#include <doctest/doctest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <imgui.h>
#include <imgui_internal.h>

#include "support/test_support.h"
#include "ui/file_browser.h"
#include "ui/null_imgui.h"

namespace plume {
namespace {

namespace stdfs = std::filesystem;

std::vector<std::string> names(const std::vector<ui::FileEntry>& entries) {
  std::vector<std::string> out;
  for (const ui::FileEntry& e : entries) out.push_back(e.name);
  return out;
}

void makeFile(const stdfs::path& path, std::size_t bytes = 0) {
  test::writeFile(path, std::string(bytes, 'x'));
}

void setTime(const stdfs::path& path, std::time_t t) {
  stdfs::last_write_time(path, stdfs::file_time_type::clock::from_sys(std::chrono::system_clock::from_time_t(t)));
}

/// Sets an environment variable for the scope, restoring it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
    ::tzset();
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
    ::tzset();
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

const ui::FileFilter kPictures{"Pictures", {".png", ".exr", ".tif", ".tiff", ".jpg", ".jpeg"}};
const ui::FileFilter kAll{"All files", {}};

/// Folders Beta, frame_10, frame_2, .cache; files A.png, b.png, frame_10.png, frame_2.png, notes.txt, .hidden.
void fillMixed(const stdfs::path& dir) {
  for (const char* f : {"frame_10", "frame_2", "Beta", ".cache"}) stdfs::create_directories(dir / f);
  for (const char* f : {"b.png", "A.png", "frame_10.png", "frame_2.png", "notes.txt", ".hidden"}) makeFile(dir / f);
}

TEST_CASE("natural order compares digit runs by value and ignores case") {
  CHECK(ui::naturalCompare("frame_2", "frame_10") < 0);
  CHECK(ui::naturalCompare("frame_10", "frame_2") > 0);
  CHECK(ui::naturalCompare("apple", "Banana") < 0);
  CHECK(ui::naturalCompare("Apple", "banana") < 0);
  CHECK(ui::naturalCompare("a1b2", "a1b10") < 0);
  CHECK(ui::naturalCompare("x", "x1") < 0);
  CHECK(ui::naturalCompare("same", "same") == 0);
  CHECK(ui::naturalCompare("x01", "x1") != 0);  // total order: equal values, different text
  CHECK(ui::naturalCompare("A", "a") != 0);
}

TEST_CASE("a listing puts folders first in natural case-insensitive order and hides dot entries") {
  test::TempDir dir("plume-fb-list");
  fillMixed(dir.path());
  const ui::Listing shown = ui::listFolder(dir.path(), {});
  CHECK(shown.error.empty());
  CHECK(names(shown.entries) == std::vector<std::string>{"Beta", "frame_2", "frame_10", "A.png", "b.png", "frame_2.png",
                                                         "frame_10.png", "notes.txt"});
  CHECK(shown.entries[0].isDir);
  CHECK(!shown.entries[3].isDir);
  const ui::Listing all = ui::listFolder(dir.path(), {.showHidden = true});
  CHECK(names(all.entries) == std::vector<std::string>{".cache", "Beta", "frame_2", "frame_10", ".hidden", "A.png",
                                                       "b.png", "frame_2.png", "frame_10.png", "notes.txt"});
}

TEST_CASE("the caller's classifier tags entries, and one that throws tags nothing") {
  test::TempDir dir("plume-fb-tag");
  makeFile(dir / "proj" / "project.json");
  makeFile(dir / "shot.vdb");
  stdfs::create_directories(dir / "plain");
  ui::ListOptions options{.classify = [](const stdfs::path& p, bool isDir) -> std::string {
    if (isDir && stdfs::exists(p / "project.json")) return "project";
    return p.extension() == ".vdb" ? "scene" : "";
  }};
  const ui::Listing l = ui::listFolder(dir.path(), options);
  REQUIRE(names(l.entries) == std::vector<std::string>{"plain", "proj", "shot.vdb"});
  CHECK(l.entries[0].tag.empty());
  CHECK(l.entries[1].tag == "project");
  CHECK(l.entries[2].tag == "scene");
  CHECK(ui::entryKind(l.entries[0]) == "folder");
  CHECK(ui::entryKind(l.entries[1]) == "project");
  options.classify = [](const stdfs::path&, bool) -> std::string { throw std::runtime_error("broken classifier"); };
  ui::Listing thrown;
  CHECK_NOTHROW(thrown = ui::listFolder(dir.path(), options));
  CHECK(thrown.entries.size() == 3);
  CHECK(thrown.entries[1].tag.empty());
}

TEST_CASE("extension filters are case-insensitive, folders always pass, All files lists every file") {
  test::TempDir dir("plume-fb-filter");
  for (const char* f : {"a.PNG", "b.exr", "c.txt", "d.TIFF", "e.Jpeg", "f.tar.gz"}) makeFile(dir / f);
  stdfs::create_directories(dir / "sub.txt");
  const ui::Listing pictures = ui::listFolder(dir.path(), {.filter = kPictures});
  CHECK(names(pictures.entries) == std::vector<std::string>{"sub.txt", "a.PNG", "b.exr", "d.TIFF", "e.Jpeg"});
  const ui::Listing all = ui::listFolder(dir.path(), {.filter = kAll});
  CHECK(all.entries.size() == 7);
  CHECK(ui::filterMatches(kPictures, "x.JpEg"));
  CHECK(!ui::filterMatches(kPictures, "x.png.txt"));
  CHECK(!ui::filterMatches(kPictures, ".png"));  // a hidden file called ".png" has no extension
  CHECK(ui::filterMatches({"archives", {".tar.gz"}}, "f.TAR.GZ"));
  CHECK(ui::filterMatches({"no dot", {"exr"}}, "b.exr"));
  CHECK(!ui::filterMatches({"no dot", {"exr"}}, "bexr"));
  CHECK(ui::filterMatches(kAll, "anything"));
}

TEST_CASE("sizes and dates are read from the folder and formatted") {
  test::TempDir dir("plume-fb-size");
  makeFile(dir / "k.bin", 1234);
  setTime(dir / "k.bin", 1797920070);
  const ui::Listing l = ui::listFolder(dir.path(), {});
  REQUIRE(l.entries.size() == 1);
  CHECK(l.entries[0].size == 1234);
  CHECK(l.entries[0].modified == 1797920070);
  CHECK(ui::formatSize(0) == "0 B");
  CHECK(ui::formatSize(512) == "512 B");
  CHECK(ui::formatSize(999) == "999 B");
  CHECK(ui::formatSize(1000) == "1.0 KB");
  CHECK(ui::formatSize(1234) == "1.2 KB");
  CHECK(ui::formatSize(1'200'000) == "1.2 MB");
  CHECK(ui::formatSize(45'600'000) == "45.6 MB");
  CHECK(ui::formatSize(999'950) == "1.0 MB");
  CHECK(ui::formatSize(123'000'000'000) == "123 GB");
  const ScopedEnv utc("TZ", "UTC");
  CHECK(ui::formatDate(1797920070) == "2026-12-22 06:14");
  CHECK(ui::formatDate(0).empty());
}

TEST_CASE("sorting by size and by date goes both ways, folders staying first") {
  test::TempDir dir("plume-fb-sort");
  stdfs::create_directories(dir / "zdir");
  stdfs::create_directories(dir / "adir");
  makeFile(dir / "small", 10);
  makeFile(dir / "big", 3000);
  makeFile(dir / "mid", 200);
  setTime(dir / "small", 1'700'000'300);
  setTime(dir / "big", 1'700'000'100);
  setTime(dir / "mid", 1'700'000'200);
  ui::Listing l = ui::listFolder(dir.path(), {.sort = {ui::SortKey::Size, false}});
  CHECK(names(l.entries) == std::vector<std::string>{"adir", "zdir", "small", "mid", "big"});
  ui::sortEntries(l.entries, {ui::SortKey::Size, true});
  CHECK(names(l.entries) == std::vector<std::string>{"adir", "zdir", "big", "mid", "small"});
  ui::sortEntries(l.entries, {ui::SortKey::Modified, false});
  CHECK(names(l.entries)[2] == "big");
  CHECK(names(l.entries)[4] == "small");
  ui::sortEntries(l.entries, {ui::SortKey::Modified, true});
  CHECK(names(l.entries)[2] == "small");
  CHECK(names(l.entries)[4] == "big");
  ui::sortEntries(l.entries, {ui::SortKey::Name, true});
  CHECK(names(l.entries) == std::vector<std::string>{"zdir", "adir", "small", "mid", "big"});
}

TEST_CASE("completion: unique, ambiguous with the common prefix, folders with '/', ~, a missing folder") {
  test::TempDir dir("plume-fb-complete");
  stdfs::create_directories(dir / "alpha" / "inner");
  makeFile(dir / "alpha" / "inside.png");
  makeFile(dir / "frame_1.png");
  makeFile(dir / "frame_10.png");
  makeFile(dir / "frame_2.exr");
  makeFile(dir / "frame_3.txt");
  makeFile(dir / ".secret.png");
  const ui::Completion unique = ui::completePath("al", dir.path(), kAll, false);
  CHECK(unique.candidates == std::vector<std::string>{"alpha/"});
  CHECK(unique.common == "alpha/");
  const ui::Completion ambiguous = ui::completePath("fr", dir.path(), kPictures, false);
  CHECK(ambiguous.candidates == std::vector<std::string>{"frame_1.png", "frame_2.exr", "frame_10.png"});
  CHECK(ambiguous.common == "frame_");
  CHECK(ui::completePath("fr", dir.path(), kAll, false).candidates.size() == 4);
  const ui::Completion inner = ui::completePath("alpha/in", dir.path(), kAll, false);
  CHECK(inner.candidates == std::vector<std::string>{"alpha/inner/", "alpha/inside.png"});
  CHECK(inner.common == "alpha/in");
  const ui::Completion absolute = ui::completePath((dir / "alpha" / "inn").string(), "/", kAll, false);
  CHECK(absolute.common == (dir / "alpha" / "inner/").string());
  CHECK(ui::completePath(".s", dir.path(), kAll, false).common == ".secret.png");  // a typed dot shows hidden
  CHECK(ui::completePath("", dir.path(), kAll, false).candidates.size() == 5);
  CHECK(ui::completePath("", dir.path(), kAll, true).candidates.size() == 6);
  const ui::Completion missing = ui::completePath("nope/x", dir.path(), kAll, false);
  CHECK(missing.candidates.empty());
  CHECK(missing.common == "nope/x");
  CHECK(ui::completePath("zz", dir.path(), kAll, false).common == "zz");
  const ScopedEnv home("HOME", dir.path().string());
  CHECK(ui::expandHome("~/alpha") == (dir / "alpha").string());
  CHECK(ui::expandHome("~user/x") == "~user/x");
  CHECK(ui::completePath("~", "/", kAll, false).common == "~/");
  const ui::Completion tilde = ui::completePath("~/al", "/", kAll, false);
  CHECK(tilde.candidates == std::vector<std::string>{"~/alpha/"});
  CHECK(ui::resolveTypedPath("/", "~/alpha/") == dir / "alpha");
  CHECK(ui::resolveTypedPath(dir.path(), "alpha/../frame_1.png") == dir / "frame_1.png");
}

TEST_CASE("the common prefix is cut at a UTF-8 character boundary") {
  test::TempDir dir("plume-fb-utf8");
  makeFile(dir / "caf\xC3\xA9.png");  // é = C3 A9
  makeFile(dir / "caf\xC3\xA8.png");  // è = C3 A8: same first byte
  CHECK(ui::completePath("c", dir.path(), kAll, false).common == "caf");
}

TEST_CASE("navigation: into a folder, to the parent, selection moves clamp, Enter and the choose button") {
  test::TempDir dir("plume-fb-nav");
  fillMixed(dir.path());
  makeFile(dir / "frame_2" / "inside.png");
  ui::FileBrowser b;
  CHECK(ui::browserNavigate(b, dir.path()));
  CHECK(b.folder == dir.path());
  REQUIRE(b.entries.size() == 8);
  CHECK(b.selected == -1);
  ui::browserMoveSelection(b, -1);
  CHECK(b.selected == 0);
  ui::browserMoveSelection(b, 2);
  CHECK(b.selected == 2);
  ui::browserMoveSelection(b, 100);
  CHECK(b.selected == 7);
  ui::browserMoveSelection(b, -100);
  CHECK(b.selected == 0);
  CHECK(b.typed.empty());  // an empty field stays empty (Backspace still goes up)
  ui::browserSelect(b, 1);
  CHECK(b.typed == "frame_2");
  ui::browserMoveSelection(b, 2);
  CHECK(b.typed == "A.png");  // a filled field follows the selection
  ui::browserSelect(b, 1);
  CHECK(!ui::browserActivate(b));  // a folder: Enter goes in
  CHECK(b.folder == dir / "frame_2");
  CHECK(names(b.entries) == std::vector<std::string>{"inside.png"});
  CHECK(b.typed.empty());
  CHECK(ui::browserParent(b));
  CHECK(b.folder == dir.path());
  REQUIRE(b.selected >= 0);
  CHECK(b.entries[b.selected].name == "frame_2");  // the folder it came from
  ui::browserSelect(b, 3);
  CHECK(ui::browserActivate(b) == dir / "A.png");
  CHECK(!ui::browserNavigate(b, dir / "notes.txt"));
  CHECK(b.error.find("not a folder") != std::string::npos);
  CHECK(b.folder == dir.path());
  CHECK(!ui::browserNavigate(b, dir / "nowhere"));
  CHECK(b.error.find("no such folder") != std::string::npos);
  b = {.folder = "/"};
  CHECK(!ui::browserParent(b));  // the root has no parent
}

TEST_CASE("typed paths: Open needs them to exist, Save names a new one, the button chooses folders") {
  test::TempDir dir("plume-fb-choose");
  fillMixed(dir.path());
  ui::FileBrowser b{.mode = ui::BrowseMode::OpenAny};
  ui::browserNavigate(b, dir.path());
  b.typed = "frame_10";
  CHECK(ui::browserActivate(b) == dir / "frame_10");  // a typed folder is chosen (ending it with '/' goes in)
  b.typed = "missing.png";
  CHECK(!ui::browserActivate(b));
  CHECK(b.error.find("no such file or folder") != std::string::npos);
  b.typed.clear();
  CHECK(ui::browserChoose(b) == dir.path());  // nothing selected or typed: the folder itself
  CHECK(b.error.empty());
  ui::browserSelect(b, 0);
  CHECK(ui::browserChoose(b) == dir / "Beta");  // the button chooses a selected folder...
  CHECK(!ui::browserActivate(b));               // ...Enter goes into it
  CHECK(b.folder == dir / "Beta");

  b = {.mode = ui::BrowseMode::OpenFile};
  ui::browserNavigate(b, dir.path());
  b.typed = "frame_2";
  CHECK(!ui::browserActivate(b));  // a folder cannot be the file: go in
  CHECK(b.folder == dir / "frame_2");
  CHECK(!ui::browserChoose(b));
  CHECK(b.error == "choose a file");

  b = {.mode = ui::BrowseMode::Save};
  ui::browserNavigate(b, dir.path());
  b.typed = "new_project";
  CHECK(ui::browserActivate(b) == dir / "new_project");
  b.typed = (dir / "frame_2" / "out.png").string();
  CHECK(ui::browserActivate(b) == dir / "frame_2" / "out.png");
  b.typed = "no_such/out.png";
  CHECK(!ui::browserActivate(b));
  CHECK(b.error.find("no such folder") != std::string::npos);
  b.typed = "frame_2/";
  CHECK(ui::browserFollowTyped(b));  // a typed folder ending in '/' is entered
  CHECK(b.folder == dir / "frame_2");
  b.typed = "new_folder/";
  CHECK(!ui::browserFollowTyped(b));
}

TEST_CASE("the browser is seeded from an existing or intended path") {
  test::TempDir dir("plume-fb-seed");
  fillMixed(dir.path());
  ui::FileBrowser b{.mode = ui::BrowseMode::OpenFile};
  ui::browserOpenAt(b, (dir / "A.png").string());
  CHECK(b.folder == dir.path());
  CHECK(b.typed == "A.png");
  CHECK(ui::browserActivate(b) == dir / "A.png");
  b = {.mode = ui::BrowseMode::OpenAny};
  ui::browserOpenAt(b, (dir / "Beta").string());
  CHECK(b.folder == dir / "Beta");
  CHECK(b.typed.empty());
  b = {.mode = ui::BrowseMode::Save};
  ui::browserOpenAt(b, (dir / "Beta").string());  // Save as over an existing folder: its name is typed
  CHECK(b.folder == dir.path());
  CHECK(b.typed == "Beta");
  CHECK(ui::browserActivate(b) == dir / "Beta");
  ui::browserOpenAt(b, (dir / "Beta").string() + "/");  // a trailing '/': save inside it
  CHECK(b.folder == dir / "Beta");
  ui::browserOpenAt(b, (dir / "new" / "deeper" / "out.png").string());
  CHECK(b.folder == dir.path());
  CHECK(b.typed == "new/deeper/out.png");
  b.cancelled = true;
  ui::browserOpenAt(b, "");
  CHECK(b.folder == stdfs::current_path());
  CHECK(!b.cancelled);
}

TEST_CASE("places: home, working folder and root, with missing recent places marked") {
  test::TempDir dir("plume-fb-places");
  stdfs::create_directories(dir / "proj");
  const ScopedEnv home("HOME", dir.path().string());
  const ui::FileBrowserModel model{.recentPlaces = {dir.path().string(), (dir / "gone").string()},
                                   .recentProjects = {(dir / "proj").string()}};
  const std::vector<ui::Place> places = ui::browserPlaces(model);
  REQUIRE(places.size() == 6);
  CHECK(places[0].path == dir.path());
  CHECK(places[1].path == stdfs::current_path());
  CHECK(places[2].path == "/");
  CHECK(places[3].kind == ui::PlaceKind::Recent);
  CHECK(places[3].exists);
  CHECK(!places[4].exists);
  CHECK(places[4].label == "gone");
  CHECK(places[5].kind == ui::PlaceKind::Project);
  CHECK(places[5].exists);
}

TEST_CASE("an unreadable folder is an error message, never an exception") {
  test::TempDir dir("plume-fb-denied");
  const ui::Listing missing = ui::listFolder(dir / "absent", {});
  CHECK(missing.entries.empty());
  CHECK(missing.error == fmt::format("cannot read {}: no such file or directory", (dir / "absent").string()));
  if (::geteuid() == 0) {
    MESSAGE("skipped the permission check: running as root, which reads a chmod 000 folder anyway");
    return;
  }
  const stdfs::path locked = dir / "locked";
  stdfs::create_directories(locked);
  makeFile(locked / "x.png");
  stdfs::permissions(locked, stdfs::perms::none);
  ui::FileBrowser b;
  bool listed = true;
  CHECK_NOTHROW(listed = ui::browserNavigate(b, locked));
  stdfs::permissions(locked, stdfs::perms::owner_all);
  CHECK(!listed);
  CHECK(b.entries.empty());
  CHECK(b.error == fmt::format("cannot read {}: permission denied", locked.string()));
}

TEST_CASE("a folder of 10,000 entries lists and builds") {
  test::TempDir dir("plume-fb-many");
  for (int i = 0; i < 10000; ++i) makeFile(dir / fmt::format("frame_{}.png", i));
  ui::FileBrowser b;
  CHECK(ui::browserNavigate(b, dir.path()));
  REQUIRE(b.entries.size() == 10000);
  CHECK(b.entries[2].name == "frame_2.png");
  CHECK(b.entries[9999].name == "frame_9999.png");
  test::NullImGui imgui;
  for (int i = 0; i < 3; ++i)
    imgui.frame([&] {
      ImGui::SetNextWindowSize(ImVec2(900, 560));
      ImGui::Begin("browser");
      CHECK(!ui::drawFileBrowser(b, {}));
      ImGui::End();
    });
  ui::browserMoveSelection(b, 1 << 30);
  CHECK(b.selected == 9999);
}

/// The browser in a modal, as the dialogs draw it, with keys and typed characters simulated.
class BrowserDialog {
 public:
  BrowserDialog(ui::FileBrowser& browser, ui::FileBrowserModel model) : b_(browser), model_(std::move(model)) {
    ImGuiIO& io = ImGui::GetIO();
    for (int k = 0; k < ImGuiKey_COUNT; ++k) io.KeyMap[k] = 300 + k;
  }
  void frame() {
    imgui_.frame([&] {
      if (!ImGui::IsPopupOpen("Open###browser")) ImGui::OpenPopup("Open###browser");
      ImGui::SetNextWindowSize(ImVec2(900, 560));
      if (!ImGui::BeginPopupModal("Open###browser")) return;
      if (auto path = ui::drawFileBrowser(b_, model_)) chosen = path;
      ImGui::EndPopup();
    });
  }
  void press(ImGuiKey key) {
    ImGuiIO& io = ImGui::GetIO();
    io.KeysDown[io.KeyMap[key]] = true;
    frame();
    io.KeysDown[io.KeyMap[key]] = false;
    frame();
  }
  void type(const std::string& text) {
    for (char c : text) ImGui::GetIO().AddInputCharacter(static_cast<unsigned char>(c));
    frame();
  }
  /// A left click on the listing's row `row` (-1: the header) in column `column`.
  void clickRow(int row, int column = 0) {
    const ImGuiTable* t = table();
    REQUIRE(t != nullptr);
    const float rowHeight = ImGui::GetTextLineHeight() + 2 * ImGui::GetStyle().CellPadding.y;
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(t->Columns[column].MinX + 10, t->OuterRect.Min.y + rowHeight * (row + 1.5f));
    for (int i = 0; i < 3; ++i) frame();  // the pointer arrives; a human's click comes frames later
    io.MouseDown[0] = true;
    frame();
    io.MouseDown[0] = false;
    frame();
  }
  /// The listing table (Dear ImGui's own record of it: rectangle, scroll).
  ImGuiTable* table() {
    const ImGuiWindow* window = ImGui::FindWindowByName("Open###browser");
    if (!window) return nullptr;
    return ImGui::TableFindByID(ImHashStr("##entries", 0, ImHashStr("file_browser", 0, window->ID)));
  }
  std::optional<stdfs::path> chosen;

 private:
  test::NullImGui imgui_;
  ui::FileBrowser& b_;
  ui::FileBrowserModel model_;
};

TEST_CASE("the panel builds in a modal and answers the keyboard") {
  test::TempDir dir("plume-fb-panel");
  fillMixed(dir.path());
  makeFile(dir / "frame_2" / "inside.png");
  ui::FileBrowser b{.mode = ui::BrowseMode::OpenAny, .filters = {kPictures, kAll}};
  ui::browserOpenAt(b, dir.path().string() + "/");
  BrowserDialog dialog(b, {.recentPlaces = {(dir / "gone").string()}, .recentProjects = {dir.path().string()}});
  for (int i = 0; i < 3; ++i) dialog.frame();
  CHECK(names(b.entries) ==
        std::vector<std::string>{"Beta", "frame_2", "frame_10", "A.png", "b.png", "frame_2.png", "frame_10.png"});
  dialog.press(ImGuiKey_DownArrow);
  dialog.press(ImGuiKey_DownArrow);
  CHECK(b.selected == 1);
  dialog.press(ImGuiKey_End);
  CHECK(b.selected == 6);
  dialog.press(ImGuiKey_Home);
  CHECK(b.selected == 0);
  dialog.press(ImGuiKey_DownArrow);
  dialog.press(ImGuiKey_Enter);  // frame_2 is a folder: Enter goes in
  CHECK(b.folder == dir / "frame_2");
  dialog.frame();
  dialog.press(ImGuiKey_Backspace);  // empty field: up, with frame_2 selected
  CHECK(b.folder == dir.path());
  REQUIRE(b.selected >= 0);
  CHECK(b.entries[b.selected].name == "frame_2");
  dialog.frame();
  dialog.type("fr");
  CHECK(b.typed == "fr");
  CHECK(b.selected == -1);  // typing takes over from the selection
  dialog.press(ImGuiKey_Tab);
  CHECK(b.typed == "frame_");
  CHECK(b.completions.size() == 4);
  dialog.type("2.");
  dialog.press(ImGuiKey_Tab);
  CHECK(b.typed == "frame_2.png");
  dialog.press(ImGuiKey_Enter);
  CHECK(dialog.chosen == dir / "frame_2.png");
  ui::browserOpenAt(b, dir.path().string() + "/");  // opened again: the field is emptied
  dialog.frame();
  CHECK(b.typed.empty());
  dialog.type("Beta/");  // a folder's name ending in '/' goes there
  CHECK(b.folder == dir / "Beta");
  CHECK(b.typed.empty());
  dialog.clickRow(3);  // Beta's content: nothing; go back up and click A.png
  CHECK(b.selected == -1);
  dialog.press(ImGuiKey_Backspace);
  CHECK(b.folder == dir.path());
  for (int i = 0; i < 30; ++i) dialog.frame();  // half a second: the next click is not a double-click
  dialog.clickRow(3);
  CHECK(b.selected == 3);
  CHECK(b.typed == "A.png");  // a click fills the field
  dialog.chosen.reset();
  dialog.clickRow(3);  // the second click of a double-click chooses
  CHECK(dialog.chosen == dir / "A.png");
  for (int i = 0; i < 30; ++i) dialog.frame();
  dialog.clickRow(-1, 2);  // the Modified header: by date, then the other way (on the next frame)
  dialog.frame();
  CHECK(b.sort.key == ui::SortKey::Modified);
  CHECK(!b.sort.descending);
  for (int i = 0; i < 30; ++i) dialog.frame();
  dialog.clickRow(-1, 2);
  dialog.frame();
  CHECK(b.sort.descending);
  CHECK(b.entries[b.selected].name == "A.png");  // the selection follows the entry
  dialog.frame();
  dialog.press(ImGuiKey_Escape);
  CHECK(b.cancelled);
}

TEST_CASE("the browser leaves the keys alone while another widget of the dialog has the keyboard") {
  test::TempDir dir("plume-fb-other");
  fillMixed(dir.path());
  ui::FileBrowser b;
  ui::browserOpenAt(b, dir.path().string() + "/");
  test::NullImGui imgui;
  ImGuiIO& io = ImGui::GetIO();
  for (int k = 0; k < ImGuiKey_COUNT; ++k) io.KeyMap[k] = 300 + k;
  char other[64] = "";
  bool focusOther = false;
  auto frame = [&] {
    imgui.frame([&] {
      ImGui::SetNextWindowSize(ImVec2(900, 600));
      ImGui::Begin("dialog");
      if (focusOther) ImGui::SetKeyboardFocusHere();
      focusOther = false;
      ImGui::InputText("project name", other, sizeof other);  // the caller's own field
      ui::drawFileBrowser(b, {});
      ImGui::End();
    });
  };
  for (int i = 0; i < 3; ++i) frame();
  focusOther = true;
  for (int i = 0; i < 3; ++i) frame();
  for (ImGuiKey key : {ImGuiKey_Backspace, ImGuiKey_DownArrow, ImGuiKey_Enter}) {
    io.KeysDown[io.KeyMap[key]] = true;
    frame();
    io.KeysDown[io.KeyMap[key]] = false;
    frame();
  }
  CHECK(b.folder == dir.path());
  CHECK(b.selected == -1);
  io.KeysDown[io.KeyMap[ImGuiKey_DownArrow]] = true;  // the other field has let go: the browser answers
  frame();
  CHECK(b.selected == 0);
}

TEST_CASE("in a 10,000-entry folder the selected row scrolls into view") {
  test::TempDir dir("plume-fb-scroll");
  for (int i = 0; i < 10000; ++i) makeFile(dir / fmt::format("f{}", i));
  ui::FileBrowser b;
  ui::browserOpenAt(b, dir.path().string() + "/");
  BrowserDialog dialog(b, {});
  for (int i = 0; i < 3; ++i) dialog.frame();
  ImGuiTable* table = dialog.table();
  REQUIRE(table != nullptr);
  const ImGuiWindow* rows = table->InnerWindow;
  CHECK(rows->ScrollMax.y > 1000.0f);
  CHECK(rows->Scroll.y == 0.0f);
  dialog.press(ImGuiKey_End);
  CHECK(b.selected == 9999);
  dialog.frame();
  CHECK(rows->Scroll.y == doctest::Approx(rows->ScrollMax.y));
  dialog.press(ImGuiKey_Home);
  dialog.frame();
  CHECK(b.selected == 0);
  CHECK(rows->Scroll.y == 0.0f);
  dialog.press(ImGuiKey_PageDown);
  CHECK(b.selected > 5);
  const int page = b.selected;
  dialog.press(ImGuiKey_PageDown);
  CHECK(b.selected == 2 * page);
  dialog.frame();
  CHECK(rows->Scroll.y > 0.0f);
}

}  // namespace
}  // namespace plume
