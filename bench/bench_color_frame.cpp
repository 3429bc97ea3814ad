// Colour optimisation on a rendered frame:
// `bench_color_frame RENDER_DIR FRAME [PROJECT] [KEY=VALUE ...]`, KEY a colour-optimisation
// setting (opacity, iterations, solver_iterations, regularization, tolerance) or underlay (the
// undercoat's opacity under the strokes, default 0).
// Reads RENDER_DIR/strokes/strokes_NNNN.bin and RENDER_DIR/attributes/attributes_NNNN.exr (any
// `plume-cli render`), optimises the strokes' colours over white paper as the transparent style
// does, and breaks the mean ΔE down by where it arises: inside / outside the medium's mask (the
// feature stage's, read from PROJECT/features when given) and by stroke coverage. It also prints the floor of one colour per stroke (each stroke painted in the
// coverage-weighted mean of the target under it, strokes mixed by their weights, no paper).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "features/feature_io.h"
#include "paint/brush_textures.h"
#include "paint/color_optimization.h"
#include "paint/pigment.h"
#include "paint/transparent.h"
#include "strokes/stroke_io.h"
#include "util/image.h"

using namespace plume;

namespace {

struct Bucket {
  const char* name;
  double sumBefore = 0, sumAfter = 0, sumFloor = 0, sumGrad = 0, sumAffine = 0;
  std::size_t n = 0;
};

std::vector<float> channel(const Image& image, const std::string& name) {
  for (int c = 0; c < image.channels; ++c)
    if (c < int(image.channelNames.size()) && image.channelNames[std::size_t(c)] == name) {
      std::vector<float> out(std::size_t(image.width) * image.height);
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = image.pixels[i * std::size_t(image.channels) + std::size_t(c)];
      return out;
    }
  std::fprintf(stderr, "attribute file lacks channel %s\n", name.c_str());
  std::exit(2);
}

glm::vec3 sampleLinear(const Image& image, int px, int py, int width, int height) {
  const float sx = std::clamp((px + 0.5f) * image.width / width - 0.5f, 0.0f, float(image.width - 1));
  const float sy = std::clamp((py + 0.5f) * image.height / height - 0.5f, 0.0f, float(image.height - 1));
  const int x0 = int(sx), y0 = int(sy), x1 = std::min(x0 + 1, image.width - 1), y1 = std::min(y0 + 1, image.height - 1);
  const float fx = sx - x0, fy = sy - y0;
  glm::vec3 out;
  for (int c = 0; c < 3; ++c) {
    const float top = (1 - fx) * image.at(x0, y0, c) + fx * image.at(x1, y0, c);
    const float bottom = (1 - fx) * image.at(x0, y1, c) + fx * image.at(x1, y1, c);
    out[c] = srgbToLinear(std::clamp((1 - fy) * top + fy * bottom, 0.0f, 1.0f));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_color_frame RENDER_DIR FRAME [PROJECT] [KEY=VALUE ...]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int frame = std::atoi(argv[2]);
  paint::ColorOptimizationSettings settings;
  double underlayOpacity = 0.0;
  std::string project;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq == std::string::npos) {
      project = arg;
    } else if (arg.substr(0, eq) == "underlay") {
      underlayOpacity = std::atof(arg.c_str() + eq + 1);
    } else if (!setFromText(settings, paint::colorOptimizationSettingsTable(), arg.substr(0, eq), arg.substr(eq + 1))) {
      std::fprintf(stderr, "unknown setting %s\n", arg.c_str());
      return 2;
    }
  }
  std::vector<float> mask;
  int maskWidth = 0, maskHeight = 0;
  if (!project.empty()) {
    const features::FrameFeatures f = features::readFeatureFrame(project + "/features", frame);
    mask = f.channel("mask");
    maskWidth = f.width, maskHeight = f.height;
  }
  strokes::FrameStrokes made = strokes::loadFrameStrokes(fmt::format("{}/strokes/strokes_{:04d}.bin", dir, frame));
  const Image attributes = readImage(fmt::format("{}/attributes/attributes_{:04d}.exr", dir, frame));
  Image target(attributes.width, attributes.height, 4);
  const char* names[4] = {"color.R", "color.G", "color.B", "color.A"};
  for (int c = 0; c < 4; ++c) {
    const std::vector<float> ch = channel(attributes, names[c]);
    for (std::size_t i = 0; i < ch.size(); ++i) target.pixels[i * 4 + std::size_t(c)] = ch[i];
  }
  const int W = made.canvas.width, H = made.canvas.height;
  const auto brush = strokes::BrushAtlas::fromImage(paint::loadBuiltinTexture(paint::BuiltinTexture::OilColor), 1, 1);
  RunContext ctx;
  std::vector<strokes::Stroke> before = made.strokes, after = made.strokes;
  Image maskImage;
  if (!mask.empty()) {
    maskImage = Image(maskWidth, maskHeight, 1);
    maskImage.pixels = mask;
  }
  const paint::ColorOptimizationReport r = paint::optimizeStrokeColors(
      after, brush, W, H, target, glm::vec3(1.0f), settings, ctx,
      {.underlay = underlayOpacity > 0 ? &target : nullptr,
       .underlayOpacity = underlayOpacity,
       .mask = maskImage.empty() ? nullptr : &maskImage});
  fmt::print(
      "frame {} {}x{}, {} strokes ({} colour nodes), opacity {}, underlay {}: mean dE {:.3f} -> {:.3f} ({:.1f}%) over "
      "{} px ({} covered px outside the mask), {} it, {:.2f} s\n",
      frame, W, H, made.strokes.size(), r.colorNodes, settings.opacity, underlayOpacity, r.meanDeltaEBefore,
      r.meanDeltaEAfter, 100.0 * r.meanDeltaEAfter / r.meanDeltaEBefore, r.pixels, r.pixelsOutsideMask, r.iterations,
      r.seconds);

  std::size_t atBound = 0;
  for (const auto& st : after)
    for (int c = 0; c < 3; ++c) {
      if (!st.corners) atBound += st.color[c] <= 0.0f || st.color[c] >= 1.0f;
      if (st.corners)
        for (const glm::vec3& k : *st.corners) atBound += k[c] <= 0.0f || k[c] >= 1.0f;
    }
  fmt::print("colour components at a bound of [0, 1] after: {} of {}\n", atBound, 3 * r.colorNodes);
  // Per-pixel breakdown (white paper; the underlay is left out of the breakdown).
  const auto L = paint::buildTransparentLayers(made.strokes, brush, W, H, settings.opacity, ctx);
  const auto& model = paint::PigmentModel::standard();
  const auto zb = paint::encodeStrokeColors(before, model), za = paint::encodeStrokeColors(after, model);
  const paint::PigmentLatent white = model.encode(glm::vec3(1.0f));
  std::vector<glm::vec3> targetLab(L.backgroundWeight.size());
  std::vector<glm::vec3> meanLab(made.strokes.size(), glm::vec3(0.0f));
  std::vector<float> mass(made.strokes.size(), 0.0f);
  for (std::size_t p = 0; p < targetLab.size(); ++p)
    if (L.pixelStart[p + 1] > L.pixelStart[p])
      targetLab[p] = paint::linearRgbToLab(sampleLinear(target, int(p % W), int(p / W), W, H));
  for (std::size_t k = 0; k < made.strokes.size(); ++k)
    for (std::uint32_t s = L.strokeStart[k]; s < L.strokeStart[k + 1]; ++s) {
      const float w = L.layerWeight[L.strokeLayers[s]];
      meanLab[k] += w * targetLab[L.strokePixel[s]];
      mass[k] += w;
    }
  for (std::size_t k = 0; k < meanLab.size(); ++k)
    if (mass[k] > 0) meanLab[k] /= mass[k];
  // The floor of a linear colour gradient along each stroke: Lab = a + b·u, u the pixel's
  // projection on the stroke's chord, fitted by weighted least squares.
  const float M = float(std::max(W, H));
  auto chordParameter = [&](std::size_t k, std::uint32_t p) {
    const glm::vec2 a = M * made.strokes[k].points.front(), b = M * made.strokes[k].points.back();
    const glm::vec2 x(float(p % W) + 0.5f, float(H) - float(p / W) - 0.5f), d = b - a;
    return glm::dot(x - a, d) / std::max(glm::dot(d, d), 1e-6f);
  };
  auto acrossParameter = [&](std::size_t k, std::uint32_t p) {
    const glm::vec2 a = M * made.strokes[k].points.front(), b = M * made.strokes[k].points.back();
    const glm::vec2 x(float(p % W) + 0.5f, float(H) - float(p / W) - 0.5f), d = glm::normalize(b - a);
    return (glm::dot(x - a, glm::vec2(d.y, -d.x))) / std::max(M * made.strokes[k].width, 1e-3f);
  };
  // Affine floor: Lab = a + b·s + c·v per stroke (v across, in widths), weighted least squares.
  std::vector<Eigen::Matrix3d> affine(meanLab.size());
  for (std::size_t k = 0; k < meanLab.size(); ++k) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero(), B = Eigen::Matrix3d::Zero();
    for (std::uint32_t s2 = L.strokeStart[k]; s2 < L.strokeStart[k + 1]; ++s2) {
      const double w = L.layerWeight[L.strokeLayers[s2]];
      const Eigen::Vector3d phi(1.0, chordParameter(k, L.strokePixel[s2]), acrossParameter(k, L.strokePixel[s2]));
      const glm::vec3 t = targetLab[L.strokePixel[s2]];
      A += w * phi * phi.transpose();
      B += w * phi * Eigen::RowVector3d(t.x, t.y, t.z);
    }
    A += 1e-6 * Eigen::Matrix3d::Identity() * (A(0, 0) + 1e-12);
    affine[k] = A.ldlt().solve(B);  // rows: coefficients of 1, s, v; columns L, a, b
  }
  std::vector<glm::vec3> gradA(meanLab.size()), gradB(meanLab.size(), glm::vec3(0.0f));
  for (std::size_t k = 0; k < meanLab.size(); ++k) {
    double su = 0, suu = 0;
    glm::dvec3 sy(0.0), suy(0.0);
    for (std::uint32_t s = L.strokeStart[k]; s < L.strokeStart[k + 1]; ++s) {
      const double w = L.layerWeight[L.strokeLayers[s]], u = chordParameter(k, L.strokePixel[s]);
      su += w * u, suu += w * u * u, sy += w * glm::dvec3(targetLab[L.strokePixel[s]]),
          suy += w * u * glm::dvec3(targetLab[L.strokePixel[s]]);
    }
    const double m = mass[k], var = suu * m - su * su;
    gradA[k] = meanLab[k];
    if (m > 0 && var > 1e-9 * m * m) {
      const glm::dvec3 slope = (suy * m - su * sy) / var;
      gradB[k] = glm::vec3(slope);
      gradA[k] = glm::vec3((sy - slope * su) / m);
    }
  }

  Bucket buckets[] = {{"all covered"}, {"mask >= 0.5"}, {"mask < 0.5"}, {"in, coverage < 0.5"}, {"in, coverage 0.5-0.9"},
                      {"in, coverage >= 0.9"}};
  for (std::size_t p = 0; p < targetLab.size(); ++p) {
    if (L.pixelStart[p + 1] == L.pixelStart[p]) continue;
    const double eb = glm::length(paint::linearRgbToLab(model.decode(paint::compositeLatent(L, p, zb, white))) - targetLab[p]);
    const double ea = glm::length(paint::linearRgbToLab(model.decode(paint::compositeLatent(L, p, za, white))) - targetLab[p]);
    glm::vec3 mix(0.0f), mixGrad(0.0f), mixAffine(0.0f);
    float wsum = 0.0f;
    for (std::uint32_t l = L.pixelStart[p]; l < L.pixelStart[p + 1]; ++l) {
      const std::uint32_t k = L.layerStroke[l];
      mix += L.layerWeight[l] * meanLab[k];
      mixGrad += L.layerWeight[l] * (gradA[k] + chordParameter(k, std::uint32_t(p)) * gradB[k]);
      const Eigen::RowVector3d phi(1.0, chordParameter(k, std::uint32_t(p)), acrossParameter(k, std::uint32_t(p)));
      const Eigen::RowVector3d lab = phi * affine[k];
      mixAffine += L.layerWeight[l] * glm::vec3(float(lab(0)), float(lab(1)), float(lab(2)));
      wsum += L.layerWeight[l];
    }
    const double ef = glm::length(mix / wsum - targetLab[p]);
    const double eg = glm::length(mixGrad / wsum - targetLab[p]);
    const double eaff = glm::length(mixAffine / wsum - targetLab[p]);
    const float inside =
        mask.empty() ? 1.0f
                     : mask[std::size_t(std::min(int((p / W) * std::size_t(maskHeight) / H), maskHeight - 1)) * maskWidth +
                            std::size_t(std::min(int((p % W) * std::size_t(maskWidth) / W), maskWidth - 1))];
    const float coverage = 1.0f - L.backgroundWeight[p];
    // Coverage buckets: pixels inside the mask only.
    Bucket* byCoverage = inside < 0.5f ? nullptr : coverage < 0.5f ? &buckets[3] : coverage < 0.9f ? &buckets[4] : &buckets[5];
    for (Bucket* b : {&buckets[0], inside >= 0.5f ? &buckets[1] : &buckets[2], byCoverage}) {
      if (!b) continue;
      b->sumBefore += eb, b->sumAfter += ea, b->sumFloor += ef, b->sumGrad += eg, b->sumAffine += eaff;
      ++b->n;
    }
  }
  fmt::print("{:18s} {:>9s} {:>8s} {:>8s} {:>8s} {:>7s} {:>14s} {:>12s}\n", "pixels", "count", "before", "after", "ratio", "floor", "gradient floor", "affine floor");
  for (const Bucket& b : buckets) {
    if (b.n == 0) continue;
    fmt::print("{:18s} {:9d} {:8.3f} {:8.3f} {:7.1f}% {:7.3f} {:14.3f} {:12.3f}\n", b.name, b.n, b.sumBefore / b.n, b.sumAfter / b.n,
               100.0 * b.sumAfter / std::max(b.sumBefore, 1e-12), b.sumFloor / b.n, b.sumGrad / b.n, b.sumAffine / b.n);
  }
  return 0;
}
