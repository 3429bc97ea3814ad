#include "scene/builtin/solver_fluid.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "util/error.h"
#include "util/hash.h"

namespace plume::scene::builtin {
namespace {

/// Fixed seed of the source perturbation (results never depend on RunContext::seed).
constexpr std::uint64_t kPerturbationSeed = 0x504C554D45534D4Bull;

// Source: a soft sphere centred at domain fraction (0.5, 0.5, kSourceHeight), radius
// kSourceRadius × domain edge, with an upward inflow of kInflow × s world units per second.
constexpr double kSourceHeight = 0.12;
constexpr double kSourceRadius = 0.085;
constexpr double kInflow = 0.6;
constexpr double kSideKick = 0.25;   ///< horizontal perturbation velocity / inflow speed
constexpr double kHeatNoise = 0.35;  ///< relative perturbation of the injected heat
// Buoyancy: acceleration = s · buoyancy · (kHeatLift · θ − kDensityWeight · density) (world/s²).
constexpr double kHeatLift = 1.6;
constexpr double kDensityWeight = 0.2;
// Cooling rates of θ (1/s).
constexpr double kSmokeCooling = 0.25;
constexpr double kFireCooling = 0.9;
// Combustion: fuel burns above θ > kIgnition at kBurnRate (1/s), releasing kHeatRelease of θ
// and kSmokeYield of smoke per unit fuel; flame decays with time constant kFlameDecay (s).
constexpr double kIgnition = 0.08;
constexpr double kBurnRate = 2.5;
constexpr double kHeatRelease = 2.0;
constexpr double kSmokeYield = 0.7;
constexpr double kFlameDecay = 0.06;

inline double smooth01(double t) {
  return t * t * (3.0 - 2.0 * t);
}

double latticeValue(std::uint64_t channel, std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t t) {
  const std::uint64_t h =
      hashValues({kPerturbationSeed, channel, std::uint64_t(x), std::uint64_t(y), std::uint64_t(z), std::uint64_t(t)});
  return double(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/// Smooth space-time value noise in [-1, 1] (lattice spacing 1 in p and t).
double valueNoise(std::uint64_t channel, const glm::dvec3& p, double t) {
  const glm::dvec3 f = glm::floor(p);
  const double tf = std::floor(t);
  const std::int64_t x0 = std::int64_t(f.x), y0 = std::int64_t(f.y), z0 = std::int64_t(f.z);
  const std::int64_t t0 = std::int64_t(tf);
  const double wx = smooth01(p.x - f.x), wy = smooth01(p.y - f.y), wz = smooth01(p.z - f.z);
  const double wt = smooth01(t - tf);
  double result = 0.0;
  for (int dt = 0; dt < 2; ++dt)
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const double w = (dx ? wx : 1 - wx) * (dy ? wy : 1 - wy) * (dz ? wz : 1 - wz) * (dt ? wt : 1 - wt);
          result += w * latticeValue(channel, x0 + dx, y0 + dy, z0 + dz, t0 + dt);
        }
  return result;
}

/// Trilinear interpolation of an array at array coordinates q (clamped into the array);
/// lo/hi receive the extrema of the 8 values used.
[[gnu::always_inline]] inline double sampleArray(const Field3& f, const glm::dvec3& q, double* lo = nullptr,
                                                 double* hi = nullptr) {
  const double qx = std::clamp(q.x, 0.0, double(f.n.x - 1));
  const double qy = std::clamp(q.y, 0.0, double(f.n.y - 1));
  const double qz = std::clamp(q.z, 0.0, double(f.n.z - 1));
  const int i = std::min(int(qx), f.n.x - 2);
  const int j = std::min(int(qy), f.n.y - 2);
  const int k = std::min(int(qz), f.n.z - 2);
  const double fx = qx - i, fy = qy - j, fz = qz - k;
  const std::size_t sx = 1, sy = std::size_t(f.n.x), sz = std::size_t(f.n.x) * f.n.y;
  const std::size_t c = f.index(i, j, k);
  const double v000 = f.v[c], v100 = f.v[c + sx], v010 = f.v[c + sy], v110 = f.v[c + sx + sy];
  const double v001 = f.v[c + sz], v101 = f.v[c + sx + sz], v011 = f.v[c + sy + sz], v111 = f.v[c + sx + sy + sz];
  if (lo) {
    *lo = std::min({v000, v100, v010, v110, v001, v101, v011, v111});
    *hi = std::max({v000, v100, v010, v110, v001, v101, v011, v111});
  }
  const double a = v000 + fx * (v100 - v000), b = v010 + fx * (v110 - v010);
  const double c0 = v001 + fx * (v101 - v001), d = v011 + fx * (v111 - v011);
  const double e = a + fy * (b - a), g = c0 + fy * (d - c0);
  return e + fz * (g - e);
}

/// RK2 (midpoint) back-trace of a cell-index position over dt seconds.
inline glm::dvec3 traceBack(const SmokeState& s, const glm::dvec3& p, double dt) {
  const double scale = dt / s.dx;
  const glm::dvec3 mid = p - 0.5 * scale * sampleVelocity(s, p);
  return p - scale * sampleVelocity(s, mid);
}

template <typename Body>
void forEachCell(const RunContext& ctx, glm::ivec3 n, Body&& body) {
  forSlices(ctx, n.z, std::int64_t(n.x) * n.y, [&](std::int64_t k) {
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) body(i, j, int(k));
  });
}

double maxFaceSpeed(const RunContext& ctx, const SmokeState& s) {
  return std::max({maxAbs(ctx, s.u), maxAbs(ctx, s.v), maxAbs(ctx, s.w)});
}

}  // namespace

SmokeState makeInitialState(const SmokeOptions& o) {
  auto bad = [](const std::string& what) { throw InputError(fmt::format("smoke solver: {}", what)); };
  if (o.resolution < 8 || o.resolution > 512) bad(fmt::format("resolution {} outside 8…512", o.resolution));
  if (o.frames < 1) bad(fmt::format("frames {} must be ≥ 1", o.frames));
  if (!(o.fps > 0.0) || !std::isfinite(o.fps)) bad("fps must be positive");
  if (o.substeps < 1 || o.substeps > 64) bad(fmt::format("substeps {} outside 1…64", o.substeps));
  if (!(o.domainSize > 0.0) || !std::isfinite(o.domainSize)) bad("domainSize must be positive");
  if (!(o.vorticity >= 0.0) || !std::isfinite(o.vorticity)) bad("vorticity must be ≥ 0");
  if (!std::isfinite(o.buoyancy)) bad("buoyancy must be finite");
  if (!(o.divergenceTarget > 0.0) || o.divergenceTarget > 1e-2) bad("divergenceTarget outside (0, 1e-2]");
  if (!(o.perturbation >= 0.0) || !std::isfinite(o.perturbation)) bad("perturbation must be ≥ 0");
  if (o.obstacle && (!(o.obstacle->radius >= 0.0) || !std::isfinite(o.obstacle->radius)))
    bad("obstacle radius must be ≥ 0");

  SmokeState s;
  s.options = o;
  s.n = o.resolution;
  s.dx = o.domainSize / o.resolution;
  const double half = o.domainSize / 2.0;
  s.lo = glm::dvec3(-half, -half, 0.0);
  const int n = s.n;
  s.u = Field3({n + 1, n, n});
  s.v = Field3({n, n + 1, n});
  s.w = Field3({n, n, n + 1});
  s.density = Field3({n, n, n});
  s.heat = s.density;
  s.fuel = s.density;
  s.flame = s.density;
  s.phi = s.density;
  s.solid.assign(std::size_t(s.density.size()), 0);
  if (o.obstacle && o.obstacle->radius > 0.0) {
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          if (glm::length(s.toWorld(glm::dvec3(i, j, k)) - o.obstacle->center) < o.obstacle->radius)
            s.solid[s.density.index(i, j, k)] = 1;
  }
  return s;
}

glm::dvec3 sampleVelocity(const SmokeState& s, const glm::dvec3& p) {
  return {sampleArray(s.u, p + glm::dvec3(0.5, 0.0, 0.0)), sampleArray(s.v, p + glm::dvec3(0.0, 0.5, 0.0)),
          sampleArray(s.w, p + glm::dvec3(0.0, 0.0, 0.5))};
}

Traces traceField(const RunContext& ctx, const SmokeState& s, glm::ivec3 n, const glm::dvec3& offset, double dt,
                  Advection scheme) {
  Traces t;
  t.n = n;
  t.offset = offset;
  const std::size_t count = std::size_t(n.x) * n.y * n.z;
  t.back.resize(count);
  if (scheme == Advection::MacCormack) t.forward.resize(count);
  forEachCell(ctx, n, [&](int i, int j, int k) {
    const glm::dvec3 a(i, j, k);
    const std::size_t c = (std::size_t(k) * n.y + j) * n.x + i;
    t.back[c] = traceBack(s, a - offset, dt) + offset;
    if (scheme == Advection::MacCormack) t.forward[c] = traceBack(s, a - offset, -dt) + offset;
  });
  return t;
}

void advectTraced(const RunContext& ctx, const Traces& t, const Field3& src, Field3& dst, Advection scheme) {
  PLUME_CHECK(src.n == t.n);
  dst.n = src.n;
  dst.v.resize(src.v.size());
  if (scheme == Advection::SemiLagrangian) {
    forEachCell(ctx, src.n, [&](int i, int j, int k) {
      const std::size_t c = src.index(i, j, k);
      dst.v[c] = sampleArray(src, t.back[c]);
    });
    return;
  }
  PLUME_CHECK(t.forward.size() == t.back.size());
  Field3 forward(src.n), lo(src.n), hi(src.n);
  forEachCell(ctx, src.n, [&](int i, int j, int k) {
    const std::size_t c = src.index(i, j, k);
    forward.v[c] = sampleArray(src, t.back[c], &lo.v[c], &hi.v[c]);
  });
  forEachCell(ctx, src.n, [&](int i, int j, int k) {
    const std::size_t c = src.index(i, j, k);
    const double backward = sampleArray(forward, t.forward[c]);
    const double corrected = forward.v[c] + 0.5 * (src.v[c] - backward);
    dst.v[c] = std::clamp(corrected, lo.v[c], hi.v[c]);
  });
}

void advectField(const RunContext& ctx, const SmokeState& s, const Field3& src, Field3& dst, const glm::dvec3& offset,
                 double dt, Advection scheme) {
  advectTraced(ctx, traceField(ctx, s, src.n, offset, dt, scheme), src, dst, scheme);
}

double maxDivergenceTimesDx(const RunContext& ctx, const SmokeState& s) {
  const int n = s.n;
  return deterministicMax(ctx, s.density.size(), [&](std::int64_t c) {
    if (s.solid[std::size_t(c)]) return 0.0;
    const int i = int(c % n), j = int((c / n) % n), k = int(c / (std::int64_t(n) * n));
    return std::abs(s.u.at(i + 1, j, k) - s.u.at(i, j, k) + s.v.at(i, j + 1, k) - s.v.at(i, j, k) +
                    s.w.at(i, j, k + 1) - s.w.at(i, j, k));
  });
}

void enforceSolidFaces(const RunContext& ctx, SmokeState& s) {
  const int n = s.n;
  auto solidAt = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= n || j >= n) return true;
    if (k >= n) return false;
    return s.isSolid(i, j, k);
  };
  forEachCell(ctx, s.u.n, [&](int i, int j, int k) {
    if (solidAt(i - 1, j, k) || solidAt(i, j, k)) s.u.at(i, j, k) = 0.0;
  });
  forEachCell(ctx, s.v.n, [&](int i, int j, int k) {
    if (solidAt(i, j - 1, k) || solidAt(i, j, k)) s.v.at(i, j, k) = 0.0;
  });
  forEachCell(ctx, s.w.n, [&](int i, int j, int k) {
    if (solidAt(i, j, k - 1) || solidAt(i, j, k)) s.w.at(i, j, k) = 0.0;
  });
}

SmokeSimulator::SmokeSimulator(const SmokeOptions& options)
    : state_(makeInitialState(options)), poisson_(state_.density.n, state_.solid) {}

void SmokeSimulator::injectSource(const RunContext& ctx) {
  SmokeState& s = state_;
  const SmokeOptions& o = s.options;
  const double edge = o.domainSize;
  const glm::dvec3 centre = s.toIndex(glm::dvec3(0.0, 0.0, kSourceHeight * edge));
  const double radius = kSourceRadius * edge / s.dx;  // cells
  const double amp = o.perturbation;
  const double noiseScale = 1.5 / radius;  // noise lattice ≈ ⅔ source radius
  const double t = s.time * 4.0;           // noise changes over ~¼ s
  const double inflow = kInflow * edge / 2.0;
  auto profile = [&](const glm::dvec3& p) {
    const double r = glm::length(p - centre) / radius;
    return std::clamp(2.0 * (1.0 - r), 0.0, 1.0);
  };
  forEachCell(ctx, s.density.n, [&](int i, int j, int k) {
    const glm::dvec3 p(i, j, k);
    const double f = profile(p);
    if (f <= 0.0 || s.isSolid(i, j, k)) return;
    const double noise = valueNoise(1, p * noiseScale, t);
    const double heat = f * std::max(0.0, 1.0 + amp * kHeatNoise * noise);
    if (o.fire) {
      s.fuel.at(i, j, k) = std::max(s.fuel.at(i, j, k), f);
      s.heat.at(i, j, k) = std::max(s.heat.at(i, j, k), 0.3 * heat);
    } else {
      s.density.at(i, j, k) = std::max(s.density.at(i, j, k), f);
      s.heat.at(i, j, k) = std::max(s.heat.at(i, j, k), heat);
    }
  });
  // Horizontal perturbation inside the source: velocity relaxes towards a noise field.
  auto kick = [&](Field3& comp, const glm::dvec3& offset, std::uint64_t channel) {
    forEachCell(ctx, comp.n, [&](int i, int j, int k) {
      const glm::dvec3 p = glm::dvec3(i, j, k) - offset;
      const double f = profile(p);
      if (f <= 0.0) return;
      const double target = amp * kSideKick * inflow * valueNoise(channel, p * noiseScale, t);
      double& value = comp.at(i, j, k);
      value += f * (target - value);
    });
  };
  if (amp > 0.0) {
    kick(s.u, glm::dvec3(0.5, 0.0, 0.0), 2);
    kick(s.v, glm::dvec3(0.0, 0.5, 0.0), 3);
  }
  forEachCell(ctx, s.w.n, [&](int i, int j, int k) {
    const glm::dvec3 p = glm::dvec3(i, j, k) - glm::dvec3(0.0, 0.0, 0.5);
    const double f = profile(p);
    if (f <= 0.0) return;
    const double target = f * inflow * std::max(0.0, 1.0 + amp * 0.3 * valueNoise(4, p * noiseScale, t));
    s.w.at(i, j, k) = std::max(s.w.at(i, j, k), target);
  });
}

void SmokeSimulator::advect(const RunContext& ctx, double dt) {
  SmokeState& s = state_;
  const Advection scheme = s.options.advection;
  Field3 u, v, w, tmp;
  advectField(ctx, s, s.u, u, {0.5, 0.0, 0.0}, dt, scheme);
  advectField(ctx, s, s.v, v, {0.0, 0.5, 0.0}, dt, scheme);
  advectField(ctx, s, s.w, w, {0.0, 0.0, 0.5}, dt, scheme);
  const Traces centres = traceField(ctx, s, s.density.n, glm::dvec3(0.0), dt, scheme);
  auto scalar = [&](Field3& f) {
    advectTraced(ctx, centres, f, tmp, scheme);
    std::swap(f.v, tmp.v);
  };
  scalar(s.density);
  scalar(s.heat);
  if (s.options.fire) {
    scalar(s.fuel);
    scalar(s.flame);
  }
  s.u = std::move(u);
  s.v = std::move(v);
  s.w = std::move(w);
  forCells(ctx, s.density.size(), [&](std::int64_t c) {
    const std::size_t q = std::size_t(c);
    if (s.solid[q]) s.density.v[q] = s.heat.v[q] = s.fuel.v[q] = s.flame.v[q] = 0.0;
  });
}

void SmokeSimulator::react(const RunContext& ctx, double dt) {
  SmokeState& s = state_;
  const bool fire = s.options.fire;
  const double cool = std::exp(-dt * (fire ? kFireCooling : kSmokeCooling));
  const double burnFraction = 1.0 - std::exp(-kBurnRate * dt);
  const double flameKeep = std::exp(-dt / kFlameDecay);
  forCells(ctx, s.density.size(), [&](std::int64_t c) {
    const std::size_t q = std::size_t(c);
    double heat = s.heat.v[q];
    if (fire) {
      double flame = s.flame.v[q] * flameKeep;
      const double fuel = s.fuel.v[q];
      if (fuel > 0.0 && heat > kIgnition) {
        const double burned = fuel * burnFraction;
        s.fuel.v[q] = fuel - burned;
        heat = std::min(1.0, heat + kHeatRelease * burned);
        s.density.v[q] += kSmokeYield * burned;
        flame = std::max(flame, std::min(1.0, fuel));
      }
      s.flame.v[q] = flame;
    }
    s.heat.v[q] = heat * cool;
  });
}

void SmokeSimulator::addForces(const RunContext& ctx, double dt) {
  SmokeState& s = state_;
  const SmokeOptions& o = s.options;
  const int n = s.n;
  const double lift = o.domainSize / 2.0 * o.buoyancy;
  // Buoyancy on w faces from the average of the two adjacent cells.
  forEachCell(ctx, s.w.n, [&](int i, int j, int k) {
    if (k == 0) return;
    const int k0 = k - 1, k1 = std::min(k, n - 1);
    const double heat = 0.5 * (s.heat.at(i, j, k0) + s.heat.at(i, j, k1));
    const double dens = 0.5 * (s.density.at(i, j, k0) + s.density.at(i, j, k1));
    s.w.at(i, j, k) += dt * lift * (kHeatLift * heat - kDensityWeight * dens);
  });
  if (o.vorticity <= 0.0) return;
  // Vorticity confinement (Fedkiw et al. 2001): f = ε Δx (N × ω), N = ∇|ω| / |∇|ω||.
  const glm::ivec3 dims(n);
  Field3 cx(dims), cy(dims), cz(dims);
  forEachCell(ctx, dims, [&](int i, int j, int k) {
    cx.at(i, j, k) = 0.5 * (s.u.at(i, j, k) + s.u.at(i + 1, j, k));
    cy.at(i, j, k) = 0.5 * (s.v.at(i, j, k) + s.v.at(i, j + 1, k));
    cz.at(i, j, k) = 0.5 * (s.w.at(i, j, k) + s.w.at(i, j, k + 1));
  });
  Field3 ox(dims), oy(dims), oz(dims), omag(dims);
  const double inv2dx = 0.5 / s.dx;
  forEachCell(ctx, dims, [&](int i, int j, int k) {
    auto d = [&](const Field3& f, int di, int dj, int dk) {
      return (f.clamped(i + di, j + dj, k + dk) - f.clamped(i - di, j - dj, k - dk)) * inv2dx;
    };
    const double wx = d(cz, 0, 1, 0) - d(cy, 0, 0, 1);
    const double wy = d(cx, 0, 0, 1) - d(cz, 1, 0, 0);
    const double wz = d(cy, 1, 0, 0) - d(cx, 0, 1, 0);
    ox.at(i, j, k) = wx;
    oy.at(i, j, k) = wy;
    oz.at(i, j, k) = wz;
    omag.at(i, j, k) = std::sqrt(wx * wx + wy * wy + wz * wz);
  });
  const double eps = o.vorticity * s.dx;
  forEachCell(ctx, dims, [&](int i, int j, int k) {
    if (s.isSolid(i, j, k)) {
      cx.at(i, j, k) = cy.at(i, j, k) = cz.at(i, j, k) = 0.0;
      return;
    }
    glm::dvec3 g((omag.clamped(i + 1, j, k) - omag.clamped(i - 1, j, k)) * inv2dx,
                 (omag.clamped(i, j + 1, k) - omag.clamped(i, j - 1, k)) * inv2dx,
                 (omag.clamped(i, j, k + 1) - omag.clamped(i, j, k - 1)) * inv2dx);
    const double len = glm::length(g);
    const glm::dvec3 nrm = len > 1e-12 ? g / len : glm::dvec3(0.0);
    const glm::dvec3 f = eps * glm::cross(nrm, glm::dvec3(ox.at(i, j, k), oy.at(i, j, k), oz.at(i, j, k)));
    cx.at(i, j, k) = f.x;
    cy.at(i, j, k) = f.y;
    cz.at(i, j, k) = f.z;
  });
  forEachCell(ctx, s.u.n, [&](int i, int j, int k) {
    if (i > 0 && i < n) s.u.at(i, j, k) += dt * 0.5 * (cx.at(i - 1, j, k) + cx.at(i, j, k));
  });
  forEachCell(ctx, s.v.n, [&](int i, int j, int k) {
    if (j > 0 && j < n) s.v.at(i, j, k) += dt * 0.5 * (cy.at(i, j - 1, k) + cy.at(i, j, k));
  });
  forEachCell(ctx, s.w.n, [&](int i, int j, int k) {
    if (k > 0) s.w.at(i, j, k) += dt * 0.5 * (cz.at(i, j, k - 1) + cz.at(i, j, std::min(k, n - 1)));
  });
}

ProjectionStats SmokeSimulator::project(const RunContext& ctx) {
  SmokeState& s = state_;
  const int n = s.n;
  enforceSolidFaces(ctx, s);
  ProjectionStats stats;
  const PoissonLevel& L = poisson_.finest();
  Field3 b(s.density.n), delta(s.density.n);
  PoissonSettings settings;
  settings.maxIterations = s.options.pressure == PressureSolver::Pcg ? 400 : 100;
  double target = s.options.divergenceTarget;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const double speed = maxFaceSpeed(ctx, s);
    if (speed <= 0.0) break;
    forEachCell(ctx, s.density.n, [&](int i, int j, int k) {
      const std::size_t c = b.index(i, j, k);
      b.v[c] = L.fluid[c] ? -(s.u.at(i + 1, j, k) - s.u.at(i, j, k) + s.v.at(i, j + 1, k) - s.v.at(i, j, k) +
                              s.w.at(i, j, k + 1) - s.w.at(i, j, k))
                          : 0.0;
    });
    settings.tolerance = target * speed;
    // The first solve starts from the previous step's pressure; corrections start from 0.
    Field3& x = attempt == 0 ? s.phi : delta;
    if (attempt > 0) delta.fill(0.0);
    const PoissonResult r = s.options.pressure == PressureSolver::Pcg
                                ? poisson_.solvePcg(ctx, b, x, settings,
                                                    s.options.pcgMultigridPreconditioner ? Preconditioner::Multigrid
                                                                                         : Preconditioner::Jacobi)
                                : poisson_.solveMultigrid(ctx, b, x, settings);
    stats.iterations += r.iterations;
    stats.converged = r.converged;
    if (attempt > 0) {
      for (std::size_t c = 0; c < s.phi.v.size(); ++c) s.phi.v[c] += delta.v[c];
    }
    auto phiAt = [&](int i, int j, int k) { return k >= n ? 0.0 : x.at(i, j, k); };
    forEachCell(ctx, s.u.n, [&](int i, int j, int k) {
      if (i > 0 && i < n && !s.isSolid(i - 1, j, k) && !s.isSolid(i, j, k))
        s.u.at(i, j, k) -= phiAt(i, j, k) - phiAt(i - 1, j, k);
    });
    forEachCell(ctx, s.v.n, [&](int i, int j, int k) {
      if (j > 0 && j < n && !s.isSolid(i, j - 1, k) && !s.isSolid(i, j, k))
        s.v.at(i, j, k) -= phiAt(i, j, k) - phiAt(i, j - 1, k);
    });
    forEachCell(ctx, s.w.n, [&](int i, int j, int k) {
      if (k > 0 && !s.isSolid(i, j, k - 1) && (k >= n || !s.isSolid(i, j, k)))
        s.w.at(i, j, k) -= phiAt(i, j, k) - phiAt(i, j, k - 1);
    });
    stats.maxDivergenceTimesDx = maxDivergenceTimesDx(ctx, s);
    stats.maxSpeed = maxFaceSpeed(ctx, s);
    if (!r.converged || stats.maxDivergenceTimesDx <= 2.0 * s.options.divergenceTarget * stats.maxSpeed) break;
    target *= 0.1;
  }
  if (stats.maxSpeed == 0.0) {
    stats.maxDivergenceTimesDx = maxDivergenceTimesDx(ctx, s);
    stats.maxSpeed = maxFaceSpeed(ctx, s);
  }
  return stats;
}

ProjectionStats SmokeSimulator::step(const RunContext& ctx, double dt) {
  ctx.cancel.check();
  injectSource(ctx);
  advect(ctx, dt);
  react(ctx, dt);
  addForces(ctx, dt);
  ProjectionStats stats = project(ctx);
  state_.step += 1;
  state_.time += dt;
  return stats;
}

}  // namespace plume::scene::builtin
