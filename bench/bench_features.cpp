/// Benchmark of the per-frame feature engine (core/features): seconds per frame per stage for
/// each quality preset, and each preset's relative L2 error against `reference` inside the
/// reference mask, per channel, plus the mean angle between the presets' and the reference's
/// apparent normals (degrees) and the median relative error of the curvatures.
///
/// Usage: bench_features [SCENE FRAME]...   (default: builtin:rising-smoke?res=64&frames=40
/// frame 30, the dense builtin:sphere (res 128, extinction 1e4: the surface limit) frame 1, plus
/// the shared offset_plume and small_fire frame 24 when ../shared is present).
/// Options: --threads N (default 2), --width N (default 512), --no-reference.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "features/frame_features.h"
#include "scene/scene.h"
#include "util/error.h"

using namespace plume;

namespace {

struct Job {
  std::string scene;
  int frame = 1;
};

double relativeL2(const features::FrameFeatures& a, const features::FrameFeatures& ref, const std::string& name) {
  if (!a.has(name) || !ref.has(name) || a.width != ref.width || a.height != ref.height) return NAN;
  const auto& x = a.channel(name);
  const auto& y = ref.channel(name);
  const auto& mask = ref.channel("mask");
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (mask[i] <= 0.5f) continue;
    double d = double(x[i]) - double(y[i]);
    num += d * d;
    den += double(y[i]) * double(y[i]);
  }
  return den > 0.0 ? std::sqrt(num / den) : (num > 0.0 ? INFINITY : 0.0);
}

/// Mean angle (degrees) between the apparent normals of `a` and `ref` inside the reference mask.
double normalAngle(const features::FrameFeatures& a, const features::FrameFeatures& ref) {
  if (!a.has("apparent_normal_x") || !ref.has("apparent_normal_x") || a.width != ref.width || a.height != ref.height)
    return NAN;
  const auto& mask = ref.channel("mask");
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] <= 0.5f) continue;
    double ax = a.channel("apparent_normal_x")[i], ay = a.channel("apparent_normal_y")[i],
           az = a.channel("apparent_normal_z")[i];
    double bx = ref.channel("apparent_normal_x")[i], by = ref.channel("apparent_normal_y")[i],
           bz = ref.channel("apparent_normal_z")[i];
    double la = std::sqrt(ax * ax + ay * ay + az * az), lb = std::sqrt(bx * bx + by * by + bz * bz);
    if (la <= 0.0 || lb <= 0.0) continue;
    double c = std::clamp((ax * bx + ay * by + az * bz) / (la * lb), -1.0, 1.0);
    sum += std::acos(c) * 180.0 / 3.14159265358979323846;
    ++count;
  }
  return count ? sum / double(count) : NAN;
}

/// Median of |a − ref| / |ref| inside the reference mask where |ref| is above 1e-3 of its
/// largest magnitude (robust to the curvatures' spikes where |∇T| is tiny).
double medianRelative(const features::FrameFeatures& a, const features::FrameFeatures& ref, const std::string& name) {
  if (!a.has(name) || !ref.has(name) || a.width != ref.width || a.height != ref.height) return NAN;
  const auto& x = a.channel(name);
  const auto& y = ref.channel(name);
  const auto& mask = ref.channel("mask");
  double peak = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (mask[i] > 0.5f) peak = std::max(peak, std::abs(double(y[i])));
  std::vector<double> rel;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (mask[i] > 0.5f && std::abs(double(y[i])) > 1e-3 * peak)
      rel.push_back(std::abs(double(x[i]) - double(y[i])) / std::abs(double(y[i])));
  if (rel.empty()) return NAN;
  std::nth_element(rel.begin(), rel.begin() + std::ptrdiff_t(rel.size() / 2), rel.end());
  return rel[rel.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Job> jobs;
  int threads = 2, width = 512;
  bool reference = true;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--width" && i + 1 < argc) {
      width = std::atoi(argv[++i]);
    } else if (a == "--no-reference") {
      reference = false;
    } else if (i + 1 < argc) {
      jobs.push_back({a, std::atoi(argv[++i])});
    }
  }
  if (jobs.empty()) {
    jobs.push_back({"builtin:rising-smoke?res=64&frames=40", 30});
    jobs.push_back({"builtin:sphere?res=128&radius=0.6&extinction_scale=10000", 1});
    // ../shared beside the repository (the source path of this file locates it).
    std::filesystem::path shared = std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared";
    for (const char* name : {"offset_plume", "small_fire"}) {
      std::filesystem::path p = shared / "data" / "scenes" / name;
      if (std::filesystem::exists(p / "scene.json")) jobs.push_back({p.string(), 24});
    }
  }

  RunContext ctx;
  ctx.threads = threads;
  const std::vector<std::string> channels = {"intensity_r",
                                             "intensity_g",
                                             "intensity_b",
                                             "intensity_l",
                                             "transmittance",
                                             "mean_free_path",
                                             "temperature",
                                             "apparent_normal_z",
                                             "mean_curvature",
                                             "gaussian_curvature",
                                             "apparent_relative_velocity_u",
                                             "apparent_relative_velocity_v"};
  try {
    for (const Job& job : jobs) {
      scene::Scene scene = scene::openScene(job.scene, ctx);
      scene::VolumeFrame vf;
      vf.frame = job.frame;
      if (scene.hasMedium()) vf = scene.volume->load(job.frame, ctx);
      std::printf("\n%s frame %d, %d threads, width %d\n", job.scene.c_str(), job.frame, threads, width);
      std::printf("%-10s %8s %8s %8s %8s %8s %8s %8s %8s %8s |", "preset", "total_s", "prepare", "cam_tau", "shadows",
                  "ambient", "sources", "geometry", "velocity", "march");
      for (const auto& c : channels) std::printf(" %10.10s", c.c_str());
      std::printf(" %10s %10s %10s\n", "normal_deg", "kmean_med", "kgauss_med");
      features::FrameFeatures ref;
      std::vector<std::string> presets = {"draft", "standard"};
      if (reference) presets.insert(presets.begin(), "reference");
      for (const std::string& preset : presets) {
        features::FeatureSettings s = features::presetSettings(preset);
        s.width = width;
        features::FrameFeatures f = features::computeFrameFeatures(scene, vf, job.frame, s, ctx);
        const auto& t = f.timings;
        std::printf("%-10s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f |", preset.c_str(), t.total, t.prepare,
                    t.cameraDepth, t.shadows, t.ambient, t.sources, t.geometry, t.velocity, t.march);
        const bool compare = preset != "reference" && reference;
        for (const auto& c : channels) std::printf(" %10.4g", compare ? relativeL2(f, ref, c) : NAN);
        std::printf(" %10.4g %10.4g %10.4g\n", compare ? normalAngle(f, ref) : NAN,
                    compare ? medianRelative(f, ref, "mean_curvature") : NAN,
                    compare ? medianRelative(f, ref, "gaussian_curvature") : NAN);
        if (preset == "reference") ref = std::move(f);
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
