#include "learn/annotation.h"

#include <cmath>

#include "util/error.h"
#include "util/fs.h"
#include "util/json_reader.h"

namespace plume::learn {

std::vector<StrokeAnnotation> readReleaseAnnotations(const std::filesystem::path& file) {
  const json::Json doc = json::parseFile(file, json::kAnnotationFile);
  const json::Reader root(doc, file.string());
  if (!root.isArray()) root.fail("an annotation file is a JSON array of strokes");
  std::vector<StrokeAnnotation> out;
  for (std::size_t i = 0; i < root.size(); ++i) {
    const json::Reader e = root[i];
    const bool legacy = e.has("ix");
    const std::vector<double> xs = e.at(legacy ? "ix" : "x").numbers();
    const std::vector<double> ys = e.at(legacy ? "iy" : "y").numbers();
    if (xs.size() != ys.size()) e.fail(fmt::format("x has {} values but y has {}", xs.size(), ys.size()));
    StrokeAnnotation s;
    s.width = legacy ? e.at("w").number() / 1024.0 : e.at("width").number();
    if (!(s.width > 0.0 && std::isfinite(s.width))) e.at(legacy ? "w" : "width").fail("width must be > 0");
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (!std::isfinite(xs[k]) || !std::isfinite(ys[k])) e.fail(fmt::format("vertex {} is not finite", k));
      s.points.push_back({xs[k], ys[k]});
    }
    e.ignore("v");
    e.finish();
    out.push_back(std::move(s));
  }
  return out;
}

void writeReleaseAnnotations(const std::filesystem::path& file, const std::vector<StrokeAnnotation>& strokes) {
  json::Json arr = json::Json::array();
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    json::Json xs = json::Json::array(), ys = json::Json::array();
    for (const glm::dvec2& p : strokes[i].points) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
    json::Json e = {{"x", xs}, {"y", ys}, {"width", strokes[i].width}};
    if (i == 0) e["v"] = "1.0";
    arr.push_back(std::move(e));
  }
  fs::writeTextAtomically(file, arr.dump(1));
}

}  // namespace plume::learn
