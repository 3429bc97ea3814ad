/// A project's render settings (project/render.h): the style's five groups — strokes, paint,
/// colour optimisation, and (project version 2) the controlled fluctuations and the orientation
/// smoothing — set from the manifest and from overrides, refused with the manifest and key path
/// when unknown or out of range; version 1 manifests still open and are saved as version 2.
#include <doctest/doctest.h>

#include <limits>

#include <cmath>
#include <type_traits>

#include "project/project.h"
#include "project/render.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/fs.h"

using namespace plume;
using namespace plume::project;

namespace {

Project withStyle(const char* style) {
  Project p;
  p.scene = "builtin:rising-smoke?res=16";
  p.style = json::Json::parse(style);
  return p;
}

std::string errorOf(const Project& p, const std::vector<std::string>& overrides = {}) {
  try {
    renderSettingsFor(p, 24.0, overrides, "/shots/a/project.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("the fluctuation and smoothing groups of a style reach the render settings") {
  const RenderSettings defaults = renderSettingsFor(Project{}, 24.0, {});
  CHECK(defaults.relocation.enabled);
  CHECK(defaults.relocation.rMax == doctest::Approx(0.04));
  CHECK(defaults.smoothing.enabled);
  const RenderSettings s = renderSettingsFor(
      withStyle(R"({"relocation": {"r_max": 0.1, "sigma_frames": 3, "seed": 7, "paper_falloff": true},
                    "smoothing": {"lambda_temporal": 0.5, "enabled": false}})"),
      24.0, {"relocation.octaves=2"});
  CHECK(s.relocation.rMax == doctest::Approx(0.1));
  CHECK(s.relocation.sigmaFrames == doctest::Approx(3.0));
  CHECK(s.relocation.seed == 7);
  CHECK(s.relocation.paperFalloff);
  CHECK(s.relocation.octaves == 2);
  CHECK(s.smoothing.lambdaTemporal == doctest::Approx(0.5));
  CHECK_FALSE(s.smoothing.enabled);
  // Every key of both tables is settable by its name (to its default).
  const json::Json reloc = settingsToJson(defaults.relocation, learn::relocationSettingsFields());
  for (auto it = reloc.begin(); it != reloc.end(); ++it)
    CHECK(errorOf(Project{}, {"relocation." + it.key() + "=" + it.value().dump()}) == "accepted");
  const json::Json smooth = settingsToJson(defaults.smoothing, learn::orientationSmoothingSettingsFields());
  for (auto it = smooth.begin(); it != smooth.end(); ++it)
    CHECK(errorOf(Project{}, {"smoothing." + it.key() + "=" + it.value().dump()}) == "accepted");
  CHECK(reloc.size() == 11);
  CHECK(smooth.size() == 7);
}

TEST_CASE("bad style groups and values name the manifest and the key path") {
  const std::string range = errorOf(withStyle(R"({"relocation": {"r_max": -1}})"));
  CHECK_MESSAGE(range.find("/shots/a/project.json") != std::string::npos, range);
  CHECK_MESSAGE(range.find("/style/relocation/r_max") != std::string::npos, range);
  const std::string window = errorOf(withStyle(R"({"smoothing": {"window_tolerance": 1.5}})"));
  CHECK_MESSAGE(window.find("/style/smoothing/window_tolerance") != std::string::npos, window);
  const std::string unknownKey = errorOf(withStyle(R"({"relocation": {"radius": 2}})"));
  CHECK_MESSAGE(unknownKey.find("/style/relocation/radius") != std::string::npos, unknownKey);
  CHECK_MESSAGE(unknownKey.find("r_max") != std::string::npos, unknownKey);  // the known keys are listed
  const std::string unknownGroup = errorOf(withStyle(R"({"fluctuations": {"r_max": 0.1}})"));
  CHECK_MESSAGE(unknownGroup.find("/style/fluctuations") != std::string::npos, unknownGroup);
  CHECK_MESSAGE(unknownGroup.find("relocation, smoothing") != std::string::npos, unknownGroup);
  const std::string notObject = errorOf(withStyle(R"({"relocation": 3})"));
  CHECK_MESSAGE(notObject.find("/style/relocation") != std::string::npos, notObject);
  const std::string override = errorOf(Project{}, {"relocation.octaves=40"});
  CHECK_MESSAGE(override.find("relocation.octaves") != std::string::npos, override);
  CHECK(errorOf(Project{}, {"relocation.r_max=big"}).find("relocation.r_max") != std::string::npos);
}

TEST_CASE("a version 1 project opens and saves as the current version with its fluctuation settings") {
  test::TempDir dir;
  test::writeFile(manifestPath(dir.path()),
                  R"({"plume_project": 1, "scene": "builtin:sphere", "exemplars": [],
                      "style": {"paint": {"style": "pencil"}}})");
  Project p = loadProject(dir.path());
  CHECK(p.style["paint"]["style"] == "pencil");
  p.style["relocation"] = {{"r_max", 0.02}};
  saveProject(dir.path(), p);
  const json::Json saved = json::parseFile(manifestPath(dir.path()), json::kProjectFile);
  CHECK(saved["plume_project"] == kProjectVersion);
  CHECK(kProjectVersion == 3);
  const Project again = loadProject(dir.path());
  CHECK(renderSettingsFor(again, 24.0, {}).relocation.rMax == doctest::Approx(0.02));
  test::writeFile(manifestPath(dir.path()), R"({"plume_project": 4, "scene": "builtin:sphere", "exemplars": []})");
  CHECK_THROWS_WITH_AS(loadProject(dir.path()), doctest::Contains("version 4"), InputError);
}

namespace {

/// Every numeric key of a table: its default is inside its range, and a value just outside
/// either finite end is refused by validate(), naming the key.
template <class S>
void checkRanges(const S& defaults, const std::vector<SettingsField<S>>& fields) {
  CHECK_NOTHROW(defaults.validate());
  for (const auto& f : fields)
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(defaults.*m)>;
          if constexpr (!std::is_same_v<T, bool>) {
            CHECK_MESSAGE(f.range.contains(double(defaults.*m)), f.key);
            for (double edge : {f.range.lo, f.range.hi}) {
              if (!std::isfinite(edge)) continue;
              const bool open = edge == f.range.lo ? f.range.loOpen : f.range.hiOpen;
              const double step = std::is_same_v<T, int> ? 1.0 : std::max(1e-6, std::abs(edge) * 1e-6);
              const double outside = open ? edge : edge + (edge == f.range.lo ? -step : step);
              if constexpr (std::is_same_v<T, int>)  // an int cannot hold it (converting would be UB)
                if (outside > double(std::numeric_limits<int>::max()) || outside < double(std::numeric_limits<int>::min()))
                  continue;
              S s = defaults;
              s.*m = T(outside);
              if (f.range.contains(double(s.*m))) continue;  // an int cannot reach just past a fractional edge
              try {
                s.validate();
                FAIL_CHECK("accepted " << f.key << " = " << outside);
              } catch (const InputError& e) {
                CHECK_MESSAGE(std::string(e.what()).find(f.key) != std::string::npos, e.what());
                CHECK_MESSAGE(std::string(e.what()).find(f.range.text()) != std::string::npos, e.what());
              }
            }
          }
        },
        f.member);
}

}  // namespace

TEST_CASE("every render setting's range is in its table: defaults inside, the edges refused by name") {
  const RenderSettings d = renderSettingsFor(Project{}, 24.0, {});
  checkRanges(d.strokes, strokes::strokeSettingsFields());
  checkRanges(d.paint, paint::paintSettingsFields());
  checkRanges(d.colorOptimization, paint::colorOptimizationSettingsTable());
  checkRanges(d.relocation, learn::relocationSettingsFields());
  checkRanges(d.smoothing, learn::orientationSmoothingSettingsFields());
  CHECK(rangeClosed(0, 1).text() == "[0, 1]");
  CHECK(rangeOpenClosed(0, 1).text() == "(0, 1]");
  CHECK(rangeAbove(0).text() == "> 0");
  CHECK(rangeAtLeast(0).text() == "≥ 0");
  CHECK(SettingRange{}.text() == "any");
  CHECK_FALSE(SettingRange{}.contains(std::nan("")));
  // A check between fields stays in validate().
  learn::RelocationSettings r;
  r.rMin = 0.5;
  r.rMax = 0.1;
  CHECK_THROWS_WITH_AS(r.validate(), doctest::Contains("r_max"), InputError);
}
