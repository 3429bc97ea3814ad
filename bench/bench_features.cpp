/// Benchmark of the per-frame feature engine (core/features): seconds per frame per stage for
/// each quality preset, and each preset's error against `reference` inside the reference mask.
///
/// Per job it prints three tables:
///   stages  wall seconds per stage (StageTimings) plus the raw basis fields (computeBasisFields
///           on the frame's channels, timed here); cpu_s is the process CPU time of the frame
///           (all threads; robust when other jobs share the cores); `smooth_s` is a run's
///           per-frame cost of the space-time basis smoothing (the frame's cosine transforms and
///           one exact solve over a ±11-frame window, features/spectral_smoother.h);
///   errors  relative L2 ‖a − ref‖/‖ref‖ inside the reference mask per channel (vectors — the
///           apparent normal (x, y, z) and the apparent velocity (u, v) — as one field), the mean
///           angle between apparent normals (degrees) and the median relative error of the
///           curvatures (robust to their spikes where |∇T| is tiny);
///   summary frame seconds (engine + raw bases), speedup of draft over standard and whether
///           draft is within 2% on intensity, transmittance, normals, temperature and velocity.
///
/// Usage: bench_features [SCENE FRAME]...   (default: builtin:rising-smoke?res=64&frames=40 and
/// res=128 frame 30, the dense builtin:sphere (res 128, extinction 1e4: the surface limit) frame 1,
/// plus the shared offset_plume and small_fire frame 24 when ../shared is present).
/// Options: --threads N (default 2), --width N (default 512), --no-reference, --repeat N (default
/// 1: each preset's best of N runs is reported), --markdown (tables as Markdown),
/// --set PRESET:key=value (overrides a setting of one preset, as `plume-cli --set`; repeatable),
/// --presets LIST (comma-separated, default draft,standard after reference; `NAME#TAG` runs
/// preset NAME as a variant that --set NAME#TAG:key=value can change, for tuning).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "features/basis_fields.h"
#include "features/feature_run.h"
#include "features/frame_features.h"
#include "features/settings_table.h"
#include "features/spectral_smoother.h"
#include "scene/scene.h"
#include "util/error.h"

using namespace plume;

namespace {

struct Job {
  std::string scene;
  int frame = 1;
};

/// Relative L2 of a (possibly vector) field given by its component channels, inside the
/// reference mask. NaN when a channel is missing on either side.
double relativeL2(const features::FrameFeatures& a, const features::FrameFeatures& ref,
                  const std::vector<std::string>& components) {
  if (a.width != ref.width || a.height != ref.height) return NAN;
  for (const auto& c : components)
    if (!a.has(c) || !ref.has(c)) return NAN;
  const auto& mask = ref.channel("mask");
  double num = 0.0, den = 0.0;
  for (const auto& c : components) {
    const auto& x = a.channel(c);
    const auto& y = ref.channel(c);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (mask[i] <= 0.5f) continue;
      double d = double(x[i]) - double(y[i]);
      num += d * d;
      den += double(y[i]) * double(y[i]);
    }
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
/// largest magnitude.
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

/// Raw basis fields of a frame (the sources feature_run.cpp uses); returns wall seconds.
double timeBasisFields(const features::FrameFeatures& f, const RunContext& ctx, double* smoothSeconds = nullptr) {
  const features::BasisSources s = features::basisSources(f);
  auto start = std::chrono::steady_clock::now();
  features::BasisFields b = features::computeBasisFields(s, ctx);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (b.fields.empty()) std::fprintf(stderr, "warning: no basis fields computed\n");
  if (smoothSeconds) {
    // A run's per-frame smoothing cost: this frame's forward transforms plus one centre solve
    // over a full ±w window (the frame's spectra stand in for its neighbours'; the weight table,
    // computed once per run, is warmed first).
    features::BasisSmoothingSettings settings;
    const int w = features::temporalWindowRadius(settings);
    features::SpectralWindowSmoother smoother(f.width, f.height, settings);
    const features::BasisSpectra warm = features::basisSpectra(smoother, b, ctx);
    std::vector<const features::BasisSpectra*> window(std::size_t(2 * w + 1), &warm);
    features::smoothBasisSpectral(smoother, window, std::size_t(w), ctx);
    auto t0 = std::chrono::steady_clock::now();
    const features::BasisSpectra spectra = features::basisSpectra(smoother, b, ctx);
    std::fill(window.begin(), window.end(), &spectra);
    features::smoothBasisSpectral(smoother, window, std::size_t(w), ctx);
    *smoothSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return seconds;
}

/// An error column: a label and the component channels compared as one field.
struct ErrorColumn {
  std::string label;
  std::vector<std::string> components;
  bool gated;  ///< part of the draft "within 2%" requirement
};

const std::vector<ErrorColumn>& errorColumns() {
  static const std::vector<ErrorColumn> kColumns = {
      {"intensity_r", {"intensity_r"}, true},
      {"intensity_g", {"intensity_g"}, true},
      {"intensity_b", {"intensity_b"}, true},
      {"transmittance", {"transmittance"}, true},
      {"normal", {"apparent_normal_x", "apparent_normal_y", "apparent_normal_z"}, true},
      {"temperature", {"temperature"}, true},
      {"velocity", {"apparent_relative_velocity_u", "apparent_relative_velocity_v"}, true},
      {"mean_free_path", {"mean_free_path"}, false},
      {"silhouette_dist", {"silhouette_distance"}, false},
      {"l_gradient", {"intensity_l_gradient"}, false},
      {"mean_curv", {"mean_curvature"}, false},
      {"gauss_curv", {"gaussian_curvature"}, false},
  };
  return kColumns;
}

/// User + system CPU seconds of this process so far.
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct PresetResult {
  std::string preset;
  features::StageTimings t;
  double bases = 0.0;
  double smooth = 0.0;  ///< per-frame basis smoothing in a run (not in frame_s or cpu_s)
  double cpu = 0.0;     ///< CPU seconds of the frame (engine + bases), all threads
  std::map<std::string, double> errors;
  double normalDeg = NAN, meanCurvMedian = NAN, gaussCurvMedian = NAN;
  double frameSeconds() const { return t.total + bases; }
};

std::string num(double v, const char* fmt = "%.3f") {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void printRow(const std::vector<std::string>& cells, bool markdown, int firstWidth = 10, int width = 10) {
  if (markdown) {
    std::printf("|");
    for (const auto& c : cells) std::printf(" %s |", c.c_str());
    std::printf("\n");
    return;
  }
  for (std::size_t i = 0; i < cells.size(); ++i)
    std::printf(i == 0 ? "%-*s" : " %*s", i == 0 ? firstWidth : width, cells[i].c_str());
  std::printf("\n");
}

void printRule(std::size_t columns, bool markdown) {
  if (!markdown) return;
  std::printf("|");
  for (std::size_t i = 0; i < columns; ++i) std::printf(i == 0 ? "---|" : "---:|");
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Job> jobs;
  int threads = 2, width = 512, repeat = 1;
  bool reference = true, markdown = false;
  std::map<std::string, std::vector<std::string>> overrides;  // preset → key=value
  std::vector<std::string> presetList = {"draft", "standard"};
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--width" && i + 1 < argc) {
      width = std::atoi(argv[++i]);
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--no-reference") {
      reference = false;
    } else if (a == "--markdown") {
      markdown = true;
    } else if (a == "--presets" && i + 1 < argc) {
      presetList.clear();
      std::string list = argv[++i];
      for (std::size_t p = 0; p <= list.size();) {
        std::size_t q = std::min(list.find(',', p), list.size());
        if (q > p) presetList.push_back(list.substr(p, q - p));
        p = q + 1;
      }
    } else if (a == "--set" && i + 1 < argc) {
      std::string v = argv[++i];
      std::size_t colon = v.find(':');
      if (colon == std::string::npos) {
        std::fprintf(stderr, "--set wants PRESET:key=value, got '%s'\n", v.c_str());
        return 2;
      }
      overrides[v.substr(0, colon)].push_back(v.substr(colon + 1));
    } else if (i + 1 < argc) {
      jobs.push_back({a, std::atoi(argv[++i])});
    }
  }
  if (jobs.empty()) {
    jobs.push_back({"builtin:rising-smoke?res=64&frames=40", 30});
    jobs.push_back({"builtin:rising-smoke?res=128&frames=40", 30});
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
  try {
    for (const Job& job : jobs) {
      scene::Scene scene = scene::openScene(job.scene, ctx);
      scene::VolumeFrame vf;
      vf.frame = job.frame;
      if (scene.hasMedium()) vf = scene.volume->load(job.frame, ctx);
      features::FrameFeatures ref;
      std::vector<std::string> presets = presetList;
      if (reference) presets.insert(presets.begin(), "reference");
      std::vector<PresetResult> results;
      int outWidth = 0, outHeight = 0;
      for (const std::string& preset : presets) {
        features::FeatureSettings s = features::presetSettings(preset.substr(0, preset.find('#')));
        s.width = width;
        features::BasisSmoothingSettings unusedSmoothing;
        features::StandardizationSettings unusedStandardization;
        for (const std::string& kv : overrides[preset]) {
          // Members the settings table does not list yet are set here.
          if (kv.rfind("silhouette_context=", 0) == 0) {
            s.silhouetteContext = std::atof(kv.c_str() + 19);
          } else if (kv.rfind("silhouette_context_pitch=", 0) == 0) {
            s.silhouetteContextPitch = std::atoi(kv.c_str() + 25);
          } else {
            features::applySetting(s, unusedSmoothing, unusedStandardization, kv);
          }
          std::printf("%s: %s\n", preset.c_str(), kv.c_str());
        }
        PresetResult r;
        r.preset = preset;
        features::FrameFeatures f;
        // The reference is run once (it only serves as ground truth); others best of `repeat`.
        const int runs = preset == "reference" ? 1 : repeat;
        for (int k = 0; k < runs; ++k) {
          const double cpu0 = cpuSeconds();
          f = features::computeFrameFeatures(scene, vf, job.frame, s, ctx);
          double b = timeBasisFields(f, ctx);
          const double cpu = cpuSeconds() - cpu0;
          double smooth = 0.0;
          if (preset != "reference") timeBasisFields(f, ctx, &smooth);
          if (k == 0 || f.timings.total + b < r.frameSeconds()) {
            r.t = f.timings;
            r.bases = b;
            r.smooth = smooth;
            r.cpu = cpu;
          }
        }
        outWidth = f.width;
        outHeight = f.height;
        if (preset != "reference" && reference) {
          for (const ErrorColumn& c : errorColumns()) r.errors[c.label] = relativeL2(f, ref, c.components);
          r.normalDeg = normalAngle(f, ref);
          r.meanCurvMedian = medianRelative(f, ref, "mean_curvature");
          r.gaussCurvMedian = medianRelative(f, ref, "gaussian_curvature");
        }
        results.push_back(r);
        if (preset == "reference") ref = std::move(f);
      }

      std::printf("\n%s%s frame %d, %d threads, %d x %d\n", markdown ? "#### " : "", job.scene.c_str(), job.frame,
                  threads, outWidth, outHeight);
      std::printf("%sstages (wall seconds; frame_s = engine total + raw bases)\n", markdown ? "\n" : "");
      std::vector<std::string> head = {"preset",   "frame_s",    "cpu_s",      "engine_s", "prepare",
                                       "cam_tau",  "shadow_tau", "ambient",    "sources",  "geometry",
                                       "velocity", "march",      "silhouette", "bases_s",  "smooth_s"};
      if (markdown) std::printf("\n");
      printRow(head, markdown);
      printRule(head.size(), markdown);
      for (const PresetResult& r : results) {
        const auto& t = r.t;
        printRow({r.preset, num(r.frameSeconds()), num(r.cpu), num(t.total), num(t.prepare), num(t.cameraDepth),
                  num(t.shadows), num(t.ambient), num(t.sources), num(t.geometry), num(t.velocity), num(t.march),
                  num(t.screen), num(r.bases), num(r.smooth)},
                 markdown);
      }
      if (!reference) continue;
      std::printf("%serrors against reference (relative L2 inside the reference mask)\n", markdown ? "\n" : "");
      if (markdown) std::printf("\n");
      std::vector<std::string> ehead = {"preset"};
      for (const ErrorColumn& c : errorColumns()) ehead.push_back(c.label);
      for (const char* extra : {"normal_deg", "kmean_med", "kgauss_med"}) ehead.push_back(extra);
      printRow(ehead, markdown, 10, 15);
      printRule(ehead.size(), markdown);
      for (const PresetResult& r : results) {
        if (r.preset == "reference") continue;
        std::vector<std::string> row = {r.preset};
        for (const ErrorColumn& c : errorColumns()) row.push_back(num(r.errors.at(c.label), "%.4f"));
        row.push_back(num(r.normalDeg, "%.2f"));
        row.push_back(num(r.meanCurvMedian, "%.4f"));
        row.push_back(num(r.gaussCurvMedian, "%.4f"));
        printRow(row, markdown, 10, 15);
      }
      const PresetResult* draft = nullptr;
      const PresetResult* standard = nullptr;
      for (const PresetResult& r : results) {
        if (r.preset == "draft") draft = &r;
        if (r.preset == "standard") standard = &r;
      }
      if (draft && standard) {
        double worst = 0.0;
        std::string worstLabel;
        for (const ErrorColumn& c : errorColumns()) {
          double e = draft->errors.at(c.label);
          if (!c.gated || std::isnan(e)) continue;
          if (e > worst) {
            worst = e;
            worstLabel = c.label;
          }
        }
        std::printf(
            "%ssummary: standard %.3f s/frame (%.3f CPU s), draft %.3f s/frame (%.3f CPU s), speedup %.2fx "
            "wall, %.2fx CPU; draft worst gated error %.4f (%s): %s 2%%\n",
            markdown ? "\n" : "", standard->frameSeconds(), standard->cpu, draft->frameSeconds(), draft->cpu,
            standard->frameSeconds() / draft->frameSeconds(), standard->cpu / draft->cpu, worst, worstLabel.c_str(),
            worst <= 0.02 ? "within" : "NOT within");
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
