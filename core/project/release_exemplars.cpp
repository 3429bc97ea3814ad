#include "project/release_exemplars.h"

#include <algorithm>
#include <map>
#include <regex>

#include <fmt/format.h>

#include "learn/annotation.h"
#include "project/project.h"
#include "util/error.h"
#include "util/image.h"

namespace plume::project {

namespace {

struct ReleaseFiles {
  std::filesystem::path annotation, exemplar, alpha;
};

/// The release files of a folder by frame number.
std::map<int, ReleaseFiles> scan(const std::filesystem::path& dir) {
  static const std::regex name(R"((annotation|exemplar|alpha)_(\d+)\.(json|png))");
  std::map<int, ReleaseFiles> out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (!std::regex_match(file, m, name)) continue;
    const std::string kind = m[1].str(), ext = m[3].str();
    if ((kind == "annotation") != (ext == "json")) continue;
    ReleaseFiles& f = out[std::stoi(m[2].str())];
    (kind == "annotation" ? f.annotation : kind == "exemplar" ? f.exemplar : f.alpha) = entry.path();
  }
  return out;
}

/// The mask of an alpha image: its alpha channel, or the grey value of a single-channel image.
Image maskOf(const Image& alpha) {
  Image m(alpha.width, alpha.height, 1);
  const int c = alpha.channels == 4 || alpha.channels == 2 ? alpha.channels - 1 : 0;
  for (std::size_t i = 0; i < m.pixels.size(); ++i) m.pixels[i] = alpha.pixels[i * std::size_t(alpha.channels) + c];
  return m;
}

/// RGBA of a colour image (RGB gets alpha 1; grey is replicated).
Image rgbaOf(const Image& img) {
  Image out(img.width, img.height, 4, 1.0f);
  for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i) {
    const float* p = &img.pixels[i * std::size_t(img.channels)];
    const bool grey = img.channels < 3;
    for (int c = 0; c < 3; ++c) out.pixels[i * 4 + std::size_t(c)] = grey ? p[0] : p[c];
    if (img.channels == 4 || img.channels == 2) out.pixels[i * 4 + 3] = p[img.channels - 1];
  }
  return out;
}

}  // namespace

std::vector<int> importReleaseExemplars(const std::filesystem::path& projectDir,
                                        const std::filesystem::path& releaseDir, const RunContext& ctx) {
  Project project = loadProject(projectDir);
  if (!std::filesystem::is_directory(releaseDir))
    throw InputError("the release exemplar folder does not exist", {.file = releaseDir.string()});
  std::map<int, ReleaseFiles> files = scan(releaseDir);
  if (files.empty() && std::filesystem::is_directory(releaseDir / "exemplar")) files = scan(releaseDir / "exemplar");
  bool anyAnnotation = false;
  for (const auto& [frame, f] : files) anyAnnotation = anyAnnotation || !f.annotation.empty();
  if (!anyAnnotation)
    throw InputError("no annotation_NNN.json in the release exemplar folder (nor in its exemplar/)",
                     {.file = releaseDir.string()});
  std::vector<int> imported;
  for (const auto& [frame, f] : files) {
    ctx.cancel.check();
    const std::filesystem::path dir = (f.annotation.empty() ? f.exemplar : f.annotation).parent_path();
    if (f.annotation.empty() && f.exemplar.empty()) continue;  // an alpha image alone: nothing to import
    if (f.annotation.empty())
      throw InputError(fmt::format("exemplar of frame {} has no annotation", frame),
                       {.file = (dir / fmt::format("annotation_{:03d}.json", frame)).string(), .frame = frame});
    if (f.exemplar.empty())
      throw InputError(fmt::format("annotation of frame {} has no painted exemplar image", frame),
                       {.file = (dir / fmt::format("exemplar_{:03d}.png", frame)).string(), .frame = frame});
    learn::ExemplarAnnotation e;
    e.frame = frame;
    e.strokes = learn::readReleaseAnnotations(f.annotation);
    e.color = rgbaOf(readImage(f.exemplar));
    e.width = e.color.width;
    e.height = e.color.height;
    if (!f.alpha.empty()) {
      const Image alpha = readImage(f.alpha);
      if (alpha.width != e.width || alpha.height != e.height)
        throw InputError(fmt::format("the alpha image is {}×{} but the exemplar is {}×{}", alpha.width, alpha.height,
                                     e.width, e.height),
                         {.file = f.alpha.string(), .frame = frame});
      e.mask = maskOf(alpha);
    }
    if (learn::ExemplarAnnotation* old = project.exemplar(frame)) {
      if (old->width > 0 && (old->width != e.width || old->height != e.height))
        throw InputError(fmt::format("the exemplar is {}×{} but the project's exemplar of frame {} is {}×{} (the "
                                     "project's width differs from the release's?)",
                                     e.width, e.height, frame, old->width, old->height),
                         {.file = f.exemplar.string(), .frame = frame});
      if (!old->regions.empty() && (old->regions.width != e.width || old->regions.height != e.height))
        old->regions = {};
      e.regions = std::move(old->regions);
      *old = std::move(e);
    } else {
      project.exemplars.push_back(std::move(e));
    }
    imported.push_back(frame);
  }
  std::sort(project.exemplars.begin(), project.exemplars.end(),
            [](const auto& a, const auto& b) { return a.frame < b.frame; });
  saveProject(projectDir, project, cancelBeforeManifest(ctx.cancel));
  return imported;
}

}  // namespace plume::project
