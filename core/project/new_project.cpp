#include "project/new_project.h"

#include "features/feature_settings.h"
#include "features/frame_features.h"
#include "learn/selection_features.h"
#include "scene/scene.h"
#include "util/error.h"

namespace plume::project {

NewProjectResult createProject(const std::string& sceneSpec, const std::filesystem::path& dir,
                               const NewProjectOptions& options, const RunContext& ctx) {
  if (std::filesystem::exists(manifestPath(dir)))
    throw InputError("a project already exists here; open it, or choose another folder",
                     {.file = manifestPath(dir).string()});
  if (options.width < 8 || options.width > 16384)
    throw InputError(fmt::format("exemplar width {} is outside 8–16384", options.width), {.key = "width"});
  features::FeatureSettings fs = features::presetSettings(options.featureQuality);
  fs.width = options.width;
  const scene::Scene scene = scene::openScene(sceneSpec, ctx);

  NewProjectResult r;
  Project& p = r.project;
  p.featureQuality = options.featureQuality;
  p.featureSettings["width"] = std::to_string(options.width);
  // Paths are stored relative to the project folder, so the two can move together.
  p.scene = sceneSpec;
  if (sceneSpec.rfind("builtin:", 0) != 0) {
    std::error_code ec;
    const auto rel =
        std::filesystem::relative(std::filesystem::absolute(sceneSpec), std::filesystem::absolute(dir), ec);
    if (!ec && !rel.empty()) p.scene = rel.string();
  }
  if (options.select) {
    learn::SelectionSettings sel = options.selection;
    const learn::SelectionData data = learn::computeSelectionData(scene, sel, ctx);
    r.selection = learn::selectExemplars(data, sel, ctx);
    p.selection = *r.selection;
    p.validationFrame = r.selection->validationFrame;
    for (int frame : r.selection->exemplars) {
      const scene::Camera cam = features::featureCamera(scene, frame, fs);
      learn::ExemplarAnnotation e;
      e.frame = frame;
      e.width = cam.width;
      e.height = cam.height;
      p.exemplars.push_back(std::move(e));
    }
  }
  saveProject(dir, p);
  return r;
}

}  // namespace plume::project
