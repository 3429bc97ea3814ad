/// Issue 19: the engine computes what a request needs — its channels and their dependencies —
/// with values bit-identical to a full computation; a feature run keeps a frame's stored layers
/// and adds only what a later request lacks.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>

#include "feature_checks.h"
#include "features/feature_catalog.h"
#include "features/feature_io.h"
#include "features/feature_request.h"
#include "features/feature_run.h"
#include "features/frame_features.h"
#include "features_test_scenes.h"
#include "scene/scene.h"
#include "support/test_support.h"

using namespace plume;
using features::FeatureRequest;

namespace {

/// A square facing the camera, behind part of the medium: the surface pass takes part.
class BackdropSource : public scene::SurfaceSource {
 public:
  std::string describe() const override { return "test backdrop"; }
  scene::TriangleMesh mesh(int) const override {
    scene::TriangleMesh m;
    m.positions = {{-0.2, 1.0, -0.2}, {0.7, 1.0, -0.2}, {0.7, 1.0, 0.6}, {-0.2, 1.0, 0.6}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
  }
  bool animated() const override { return false; }
};

scene::Scene smokeScene(bool withSurface) {
  scene::Scene s = scene::openScene("builtin:rising-smoke?res=16&frames=3", {});
  if (withSurface) {
    scene::Surface surf;
    surf.name = "backdrop";
    surf.objectId = 3;
    surf.color = glm::dvec3(0.6);
    surf.source = std::make_shared<BackdropSource>();
    s.surfaces.push_back(surf);
  }
  return s;
}

/// A preset at 48 px; "split": standard with the normals filtered apart from the curvatures.
features::FeatureSettings settingsFor(const std::string& preset) {
  features::FeatureSettings s = features::presetSettings(preset == "split" ? "standard" : preset);
  s.width = 48;
  if (preset == "split") s.normalFilterVoxels = 1.6;
  return s;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

/// Every channel of `part` is the full computation's, bit for bit, and `part` holds exactly the
/// plan's computed channels.
void checkSubset(const features::FrameFeatures& part, const features::FrameFeatures& full) {
  for (const auto& [name, values] : part.channels) {
    const std::string n = name;  // doctest's macros are lambdas: clang 14 cannot capture bindings
    INFO("channel " << n);
    REQUIRE(full.has(n));
    CHECK(sameBits(values, full.channel(n)));
    CHECK(part.plan.computes(n));
  }
  for (const features::ChannelPlan& c : part.plan.channels) {
    const bool raw = std::find(features::knownChannels().begin(), features::knownChannels().end(), c.name) !=
                     features::knownChannels().end();
    if (!raw) continue;
    INFO("channel " << c.name << ": " << c.reason);
    CHECK(part.has(c.name) == (c.computed && full.has(c.name)));
  }
}

}  // namespace

TEST_CASE("the plan: a request's channels, their passes' dependencies and the scene's limits, each with why") {
  const scene::Scene sphere = scene::openScene("builtin:sphere?res=16&frames=2", {});
  const auto catalog = features::featureCatalog(sphere);
  const features::FeatureSettings draft = features::presetSettings("draft");

  // A style reading silhouette_distance and one basis of the lightness: the silhouette pass, and
  // the light pass for the basis's input; nothing geometric, no velocity (the ball is still).
  const auto plan = features::planFeatures(
      FeatureRequest::of({"silhouette_distance", "apparent_relative_velocity_u"}, {"intensity_gradient_perp"}), draft,
      catalog);
  CHECK(plan.silhouette);
  CHECK(plan.light);
  CHECK_FALSE(plan.geometry());
  CHECK_FALSE(plan.gradient);
  CHECK(plan.basisPairs == std::set<std::string>{"intensity_gradient"});
  const nlohmann::json j = plan.toJson();
  CHECK(j["computed"]["silhouette_distance"] == "requested");
  CHECK(j["computed"]["intensity_l_tonemapped"] == "input of the intensity_gradient bases");
  CHECK(j["computed"]["mask"].get<std::string>().find("always") != std::string::npos);
  CHECK(j["skipped"]["apparent_normal_x"] == "not requested");
  CHECK(j["skipped"]["apparent_relative_velocity_u"].get<std::string>().find("not in this scene") == 0);
  CHECK(j["skipped"]["temperature"].get<std::string>().find("no temperature grid") != std::string::npos);

  // The standard preset's adaptive rays find edges in the intensity: the light pass whatever.
  const auto standard =
      features::planFeatures(FeatureRequest::of({"apparent_normal_x"}), features::presetSettings("standard"), catalog);
  CHECK(standard.light);
  CHECK(standard.normals);
  CHECK_FALSE(standard.curvatures);
  CHECK(standard.toJson()["computed"]["intensity_g"] == "adaptive sampling finds its edge pixels from the intensity");
  // The gradient needs the lightness.
  CHECK(features::planFeatures(FeatureRequest::of({"intensity_l_gradient"}), draft, catalog).light);

  CHECK_THROWS_WITH_AS(FeatureRequest::of({"intensity"}), doctest::Contains("unknown feature channel 'intensity'"),
                       InputError);
  CHECK_THROWS_WITH_AS(FeatureRequest::named({"silhouette_guided_side"}), doctest::Contains("unknown basis"),
                       InputError);
  CHECK(FeatureRequest::named({"mask", "silhouette_guided_para"}).bases == std::set<std::string>{"silhouette_guided"});
}

TEST_CASE("a request computes only its channels and their dependencies, bit-identical to the full computation") {
  const std::vector<FeatureRequest> requests = {
      FeatureRequest::of({"silhouette_distance"}),
      FeatureRequest::of({"apparent_normal_x"}),
      FeatureRequest::of({"mean_curvature"}),
      FeatureRequest::of({"apparent_relative_velocity_u"}),
      FeatureRequest::of({"temperature", "mean_free_path", "object_id"}),
      FeatureRequest::of({"intensity_l", "silhouette_distance", "mask"}, {"silhouette_guided_perp"}),
      FeatureRequest::of({"intensity_l_gradient"}),
  };
  for (const bool surface : {false, true}) {
    const scene::Scene scene = smokeScene(surface);
    for (const char* preset : {"draft", "standard", "split"}) {
      const features::FeatureSettings settings = settingsFor(preset);
      const features::FrameFeatures full = features::computeFrameFeatures(scene, 2, settings, test::testContext());
      CHECK(full.has("temperature"));
      CHECK(full.has("apparent_relative_velocity_u"));
      if (surface) {
        const std::vector<float>& ids = full.channel("object_id");
        CHECK(std::count(ids.begin(), ids.end(), 3.0f) > 0);  // the backdrop is seen
      }
      for (const FeatureRequest& r : requests) {
        CAPTURE(surface);
        CAPTURE(preset);
        CAPTURE(r.toJson().dump());
        const features::FrameFeatures part = features::computeFrameFeatures(scene, 2, settings, test::testContext(), r);
        checkSubset(part, full);
        CHECK(part.channels.size() < full.channels.size());
      }
    }
  }
  // What was skipped is skipped: a silhouette-only draft frame has no intensity, normals or
  // velocity, and did no light or geometry work.
  const scene::Scene scene = smokeScene(false);
  const features::FrameFeatures only = features::computeFrameFeatures(
      scene, 2, settingsFor("draft"), test::testContext(), FeatureRequest::of({"silhouette_distance"}));
  CHECK(only.has("silhouette_distance"));
  CHECK(only.has("transmittance"));
  CHECK(only.has("mask"));
  CHECK_FALSE(only.has("intensity_r"));
  CHECK_FALSE(only.has("apparent_normal_x"));
  CHECK_FALSE(only.has("apparent_relative_velocity_u"));
  CHECK(only.timings.cameraDepth == 0.0);
  CHECK(only.timings.shadows == 0.0);
}

TEST_CASE("a feature run writes what it was asked for; a later request adds only what is missing") {
  const scene::Scene scene = smokeScene(false);
  test::TempDir dir;
  features::FeatureRunOptions full;
  full.frames = {1, 2, 3};
  full.settings = settingsFor("draft");
  full.preset = "draft";
  full.outDir = dir / "full";
  features::computeFeatureSequence(scene, full, test::testContext());

  // First the silhouette and its basis, then the velocity and its basis as well.
  features::FeatureRunOptions part = full;
  part.outDir = dir / "part";
  part.request = FeatureRequest::of({"silhouette_distance"}, {"silhouette_guided"});
  const nlohmann::json first = features::computeFeatureSequence(scene, part, test::testContext());
  CHECK(first["plan"]["computed"].contains("silhouette_guided_perp"));
  CHECK(first["plan"]["skipped"]["apparent_normal_x"] == "not requested");
  const features::FeaturePlan silhouettePlan =
      features::planFeatures(part.request, part.settings, features::featureCatalog(scene));
  // Frame 1 is not a statistics frame (every 6th): it holds the request's layers only.
  CHECK(features::storedLayers(part.outDir, 1) == silhouettePlan.layers());
  CHECK(features::missingFrom(silhouettePlan, features::storedLayers(part.outDir, 1)).empty());

  const FeatureRequest wider =
      FeatureRequest::of({"silhouette_distance", "apparent_relative_velocity_u"}, {"silhouette_guided",
                                                                                  "apparent_relative_velocity"});
  const features::FeaturePlan widerPlan = features::planFeatures(wider, part.settings, features::featureCatalog(scene));
  const FeatureRequest lack = features::missingFrom(widerPlan, features::storedLayers(part.outDir, 1));
  CHECK(lack.channels.count("apparent_relative_velocity_u") == 1);
  CHECK(lack.channels.count("silhouette_distance") == 0);
  CHECK(lack.bases == std::set<std::string>{"apparent_relative_velocity"});
  part.request = lack;
  const nlohmann::json second = features::computeFeatureSequence(scene, part, test::testContext());
  CHECK(second["plan"]["skipped"]["silhouette_distance"] == "not requested");  // not computed again
  CHECK(second["stage_seconds"]["context_march"].get<double>() == 0.0);
  CHECK(second["stage_seconds"]["camera_depth"].get<double>() == 0.0);  // statistics reused: no full frame
  CHECK(second["stats"]["source"] != "computed");

  // The frame now holds both requests' layers, each bit-identical to the full run's.
  for (int frame : {1, 2, 3}) {
    CAPTURE(frame);
    const features::FrameFeatures a = features::readFeatureFrame(part.outDir, frame);
    const features::FrameFeatures b = features::readFeatureFrame(full.outDir, frame);
    for (const std::string& layer : widerPlan.layers()) {
      CAPTURE(layer);
      REQUIRE(a.has(layer));
      CHECK(sameBits(a.channel(layer), b.channel(layer)));
    }
    CHECK(features::missingFrom(widerPlan, features::storedLayers(part.outDir, frame)).empty());
  }
  // The statistics are the full shot's: computed from every channel of the sample.
  CHECK(first["standardization"] ==
        features::computeFeatureSequence(scene, full, test::testContext())["standardization"]);
}

namespace {

/// Rising smoke whose first frame has no temperature grid (a cache whose emitter starts late).
class ColdStartSource : public scene::VolumeSource {
 public:
  explicit ColdStartSource(std::shared_ptr<const scene::VolumeSource> inner) : inner_(std::move(inner)) {}
  std::string describe() const override { return "cold start"; }
  scene::VolumeFrame load(int frame, const RunContext& ctx) const override {
    scene::VolumeFrame f = inner_->load(frame, ctx);
    if (frame == 1) f.scalars.erase("temperature");
    return f;
  }
  std::vector<scene::GridInfo> inspect(int frame, const RunContext& ctx) const override {
    return inner_->inspect(frame, ctx);
  }
  std::vector<std::string> channels() const override { return inner_->channels(); }

 private:
  std::shared_ptr<const scene::VolumeSource> inner_;
};

}  // namespace

TEST_CASE("a layer a frame's data does not yield is recorded, not computed again by every request") {
  scene::Scene scene = smokeScene(false);
  scene.volume = std::make_shared<ColdStartSource>(scene.volume);
  test::TempDir dir;
  features::FeatureRunOptions o;
  o.frames = {1, 2};
  o.settings = settingsFor("draft");
  o.preset = "draft";
  o.bases = false;
  o.outDir = dir / "f";
  o.request = FeatureRequest::of({"temperature"});
  features::computeFeatureSequence(scene, o, test::testContext());
  const features::FeaturePlan plan = features::planFeatures(o.request, o.settings, features::featureCatalog(scene));
  CHECK(plan.temperature);
  const features::FrameFeatures one = features::readFeatureFrame(o.outDir, 1);
  CHECK_FALSE(one.has("temperature"));  // nothing to integrate
  CHECK(features::readFeatureFrame(o.outDir, 2).has("temperature"));
  CHECK(features::storedLayers(o.outDir, 1).count("temperature") == 1);  // recorded as absent
  CHECK(features::missingFrom(plan, features::storedLayers(o.outDir, 1)).empty());
  CHECK(features::missingFrom(plan, features::storedLayers(o.outDir, 2)).empty());

  // Bases a run without bases did not make are not "absent": a later request computes them.
  o.request = FeatureRequest::of({"silhouette_distance"}, {"silhouette_guided"});
  features::computeFeatureSequence(scene, o, test::testContext());
  const features::FeaturePlan withBases =
      features::planFeatures(o.request, o.settings, features::featureCatalog(scene));
  CHECK(features::missingFrom(withBases, features::storedLayers(o.outDir, 2)).bases ==
        std::set<std::string>{"silhouette_guided"});
}
