#include "features/apparent_geometry.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "features/march.h"
#include "util/error.h"
#include "util/parallel.h"

namespace plume::features {

namespace {

/// Half-sample-symmetric reflection of an index into [0, n) (…c b a | a b c…).
int reflectIndex(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * n;
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - 1 - i;
}

/// (∂index/∂world)ᵀ: maps index-space gradients to world-space ones.
glm::dmat3 gradientMap(const glm::dmat4& worldToIndex) {
  return glm::transpose(glm::dmat3(worldToIndex));
}

/// n̂ = g/|g| in the view frame, 0 where |g| < kGradientGuard (eq. 12).
void viewNormal(const glm::dvec3& g, const ViewFrame& view, double* out) {
  const double len = glm::length(g);
  const glm::dvec3 n = len >= kGradientGuard ? view.toView(g / len) : glm::dvec3(0.0);
  out[0] = n.x;
  out[1] = n.y;
  out[2] = n.z;
}

/// Goldman's κ_G and κ_m of the level set of T̃ through the point (world g and H; spec §5.3).
void curvatures(const glm::dvec3& g, const glm::dmat3& h, double* out) {
  out[0] = out[1] = 0.0;
  const double g2 = glm::dot(g, g);
  const double len = std::sqrt(g2);
  if (!(len > kGradientGuard)) return;
  // Cofactor matrix of the symmetric H (its adjugate).
  glm::dmat3 adj;
  adj[0][0] = h[1][1] * h[2][2] - h[1][2] * h[2][1];
  adj[1][1] = h[0][0] * h[2][2] - h[0][2] * h[2][0];
  adj[2][2] = h[0][0] * h[1][1] - h[0][1] * h[1][0];
  adj[0][1] = adj[1][0] = h[0][2] * h[2][1] - h[0][1] * h[2][2];
  adj[0][2] = adj[2][0] = h[0][1] * h[1][2] - h[0][2] * h[1][1];
  adj[1][2] = adj[2][1] = h[0][2] * h[1][0] - h[0][0] * h[1][2];
  const double trace = h[0][0] + h[1][1] + h[2][2];
  out[0] = glm::dot(g, adj * g) / (g2 * g2);
  out[1] = -(glm::dot(g, h * g) - g2 * trace) / (2.0 * g2 * len);
}

class NormalIntegrand final : public LineIntegrand {
 public:
  NormalIntegrand(std::shared_ptr<const scene::DenseGrid> t, const glm::dmat4& worldToIndex, const ViewFrame& view)
      : t_(std::move(t)), toWorld_(gradientMap(worldToIndex)), view_(view) {}
  int components() const override { return 3; }
  void sample(const glm::dvec3& p, double* out) const override {
    glm::dvec3 g(0.0);
    if (t_ && !t_->empty()) g = toWorld_ * t_->gradientCubic(p + double(kSplinePad));
    viewNormal(g, view_, out);
  }
  void surface(const SurfacePoint& hit, double* out) const override {
    const glm::dvec3 n = view_.toView(hit.normal);
    out[0] = n.x;
    out[1] = n.y;
    out[2] = n.z;
  }

 private:
  std::shared_ptr<const scene::DenseGrid> t_;
  glm::dmat3 toWorld_;
  ViewFrame view_;
};

class CurvatureIntegrand final : public LineIntegrand {
 public:
  CurvatureIntegrand(std::shared_ptr<const scene::DenseGrid> t, const glm::dmat4& worldToIndex)
      : t_(std::move(t)), toWorld_(gradientMap(worldToIndex)) {}
  int components() const override { return 2; }
  void sample(const glm::dvec3& p, double* out) const override {
    out[0] = out[1] = 0.0;
    if (!t_ || t_->empty()) return;
    glm::dvec3 gi(0.0);
    glm::dmat3 hi(0.0);
    t_->evalCubic(p + double(kSplinePad), nullptr, &gi, &hi);
    curvatures(toWorld_ * gi, toWorld_ * hi * glm::transpose(toWorld_), out);
  }
  void surface(const SurfacePoint& hit, double* out) const override {
    out[0] = hit.gaussianCurvature;
    out[1] = hit.meanCurvature;
  }

 private:
  std::shared_ptr<const scene::DenseGrid> t_;
  glm::dmat3 toWorld_;
};

/// Normals and curvatures from one spline evaluation of a shared T̃.
class GeometryIntegrand final : public LineIntegrand {
 public:
  GeometryIntegrand(std::shared_ptr<const scene::DenseGrid> t, const glm::dmat4& worldToIndex, const ViewFrame& view)
      : t_(std::move(t)), toWorld_(gradientMap(worldToIndex)), view_(view) {}
  int components() const override { return 5; }
  void sample(const glm::dvec3& p, double* out) const override {
    glm::dvec3 gi(0.0);
    glm::dmat3 hi(0.0);
    if (t_ && !t_->empty()) t_->evalCubic(p + double(kSplinePad), nullptr, &gi, &hi);
    const glm::dvec3 g = toWorld_ * gi;
    viewNormal(g, view_, out);
    curvatures(g, toWorld_ * hi * glm::transpose(toWorld_), out + 3);
  }
  void surface(const SurfacePoint& hit, double* out) const override {
    const glm::dvec3 n = view_.toView(hit.normal);
    out[0] = n.x;
    out[1] = n.y;
    out[2] = n.z;
    out[3] = hit.gaussianCurvature;
    out[4] = hit.meanCurvature;
  }

 private:
  std::shared_ptr<const scene::DenseGrid> t_;
  glm::dmat3 toWorld_;
  ViewFrame view_;
};

class VelocityIntegrand final : public LineIntegrand {
 public:
  VelocityIntegrand(std::vector<glm::vec2> nodes, glm::ivec3 dims, MotionCameras cams, std::vector<glm::dvec3> a,
                    std::vector<glm::dvec3> b, bool lastFrame)
      : nodes_(std::move(nodes)),
        dims_(dims),
        cams_(std::move(cams)),
        a_(std::move(a)),
        b_(std::move(b)),
        lastFrame_(lastFrame) {}
  int components() const override { return 2; }
  void sample(const glm::dvec3& p, double* out) const override {
    glm::dvec2 v(0.0);
    if (!nodes_.empty())
      forTrilinear(dims_, p, [&](std::size_t n, float w) { v += double(w) * glm::dvec2(nodes_[n]); });
    out[0] = v.x;
    out[1] = v.y;
  }
  void surface(const SurfacePoint& hit, double* out) const override {
    glm::dvec3 x = hit.position, moved = hit.position;
    const glm::uvec3 t = hit.vertices;
    const bool tracked = !a_.empty() && a_.size() == b_.size() && std::max({t.x, t.y, t.z}) < a_.size();
    if (tracked) {
      const double w1 = hit.barycentric.x, w2 = hit.barycentric.y, w0 = 1.0 - w1 - w2;
      const glm::dvec3 pa = w0 * a_[t.x] + w1 * a_[t.y] + w2 * a_[t.z];
      const glm::dvec3 pb = w0 * b_[t.x] + w1 * b_[t.y] + w2 * b_[t.z];
      // The hit lies on the mesh of the current frame: a's at a regular frame, b's at the last.
      if (lastFrame_)
        x = hit.position + (pa - pb);
      else
        moved = hit.position + (pb - pa);
    }
    const glm::dvec2 v = cams_.velocity(x, moved);
    out[0] = v.x;
    out[1] = v.y;
  }

 private:
  std::vector<glm::vec2> nodes_;
  glm::ivec3 dims_;
  MotionCameras cams_;
  std::vector<glm::dvec3> a_, b_;
  bool lastFrame_;
};

}  // namespace

int LineIntegrands::add(std::unique_ptr<LineIntegrand> integrand) {
  const int n = integrand->components();
  if (components_ + n > kMaxLineComponents)
    throw InternalError(
        fmt::format("line integrands need {} components, at most {}", components_ + n, kMaxLineComponents));
  const int offset = components_;
  offsets_.push_back(offset);
  items_.push_back(std::move(integrand));
  components_ += n;
  return offset;
}

void LineIntegrands::sample(const glm::dvec3& p, double* out) const {
  for (std::size_t i = 0; i < items_.size(); ++i) items_[i]->sample(p, out + offsets_[i]);
}

void LineIntegrands::surface(const SurfacePoint& hit, double* out) const {
  for (std::size_t i = 0; i < items_.size(); ++i) items_[i]->surface(hit, out + offsets_[i]);
}

std::vector<float> nodeTransmittance(const NodeFields& nodes) {
  std::vector<float> t(nodes.cameraDepth.size());
  for (std::size_t n = 0; n < t.size(); ++n) t[n] = float(std::exp(-double(nodes.cameraDepth[n])));
  return t;
}

std::vector<float> gaussianFilter(const std::vector<float>& field, const glm::ivec3& dims, double sigmaVoxels,
                                  const RunContext& ctx) {
  std::vector<float> a = field;
  if (!(sigmaVoxels > 0.0) || field.empty()) return a;
  const int radius = int(std::floor(4.0 * sigmaVoxels + 0.5));
  std::vector<double> w(std::size_t(2 * radius + 1));
  double sum = 0.0;
  for (int d = -radius; d <= radius; ++d) {
    w[std::size_t(d + radius)] = std::exp(-0.5 * d * d / (sigmaVoxels * sigmaVoxels));
    sum += w[std::size_t(d + radius)];
  }
  for (double& x : w) x /= sum;
  std::vector<float> wf(w.begin(), w.end());
  std::vector<float> b(a.size());
  const std::size_t stride[3] = {1, std::size_t(dims.x), std::size_t(dims.x) * std::size_t(dims.y)};
  for (int axis = 0; axis < 3; ++axis) {
    const int len = dims[axis];
    const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
    const std::int64_t lines = std::int64_t(dims[u]) * dims[v];
    parallelFor(
        ctx, 0, lines,
        [&](std::int64_t line) {
          // The line, reflected at both ends, in a contiguous buffer: a branch-free,
          // vectorisable convolution (float sums of ≤ 2·4σ + 1 terms).
          thread_local std::vector<float> padded;
          padded.resize(std::size_t(len + 2 * radius));
          const int iu = int(line % dims[u]), iv = int(line / dims[u]);
          const std::size_t base = std::size_t(iu) * stride[u] + std::size_t(iv) * stride[v];
          for (int i = -radius; i < len + radius; ++i)
            padded[std::size_t(i + radius)] = a[base + std::size_t(reflectIndex(i, len)) * stride[axis]];
          for (int i = 0; i < len; ++i) {
            const float* p = padded.data() + i;
            float s = 0.0f;
            for (int d = 0; d <= 2 * radius; ++d) s += wf[std::size_t(d)] * p[d];
            b[base + std::size_t(i) * stride[axis]] = s;
          }
        },
        64);
    std::swap(a, b);
  }
  return a;
}

scene::DenseGrid splineGrid(const std::vector<float>& field, const glm::ivec3& dims) {
  const glm::ivec3 pd = dims + 2 * kSplinePad;
  scene::DenseGrid g(pd, glm::dmat4(1.0), 0.0f);
  for (int k = 0; k < pd.z; ++k)
    for (int j = 0; j < pd.y; ++j)
      for (int i = 0; i < pd.x; ++i) {
        const int si = std::clamp(i - kSplinePad, 0, dims.x - 1);
        const int sj = std::clamp(j - kSplinePad, 0, dims.y - 1);
        const int sk = std::clamp(k - kSplinePad, 0, dims.z - 1);
        g.at(i, j, k) = field[(std::size_t(sk) * dims.y + std::size_t(sj)) * dims.x + std::size_t(si)];
      }
  return g;
}

ViewFrame::ViewFrame(const scene::Camera& cam) {
  const glm::dmat4& m = cam.cameraToWorld;
  back = glm::normalize(glm::dvec3(m[2]));
  const glm::dvec3 u(m[1]);
  up = glm::normalize(u - glm::dot(u, back) * back);
  right = glm::cross(up, back);
}

glm::dvec2 MotionCameras::velocity(const glm::dvec3& x, const glm::dvec3& moved) const {
  constexpr double kMinDepth = 0.05;
  const auto pa = a.project(x);
  const auto pb = b.project(moved);
  if (!pa || !pb || pa->z < kMinDepth || pb->z < kMinDepth) return glm::dvec2(0.0);
  // Pixel coordinates of a and b share the feature resolution; +y of pixels points down.
  const double scale = 1.0 / (double(std::max(a.width, a.height)) * dt);
  return {(pb->x - pa->x) * scale, -(pb->y - pa->y) * scale};
}

std::vector<glm::vec2> nodeScreenVelocity(const PreparedVolume& vol, const NodeFields& nodes,
                                          const scene::VectorGrid* velocity, const MotionCameras& cams, bool lastFrame,
                                          const RunContext& ctx) {
  std::vector<glm::vec2> out(std::size_t(vol.nodeCount()), glm::vec2(0.0f));
  const glm::ivec3 dims = vol.dims;
  const bool hasVelocity = velocity && !velocity->empty();
  const glm::dmat4 toVelocity = hasVelocity ? velocity->x.worldToIndex() : glm::dmat4(1.0);
  parallelFor(
      ctx, 0, std::int64_t(nodes.active.size()),
      [&](std::int64_t a) {
        const std::uint32_t n = nodes.active[std::size_t(a)];
        const int i = int(n % std::uint32_t(dims.x));
        const int j = int((n / std::uint32_t(dims.x)) % std::uint32_t(dims.y));
        const int k = int(n / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
        const glm::dvec3 x = vol.nodeWorld(i, j, k);
        glm::dvec3 v(0.0);
        if (hasVelocity) v = velocity->sampleTrilinear(glm::dvec3(toVelocity * glm::dvec4(x, 1.0)));
        const glm::dvec3 step = cams.dt * v;
        const glm::dvec2 uv = lastFrame ? cams.velocity(x - step, x) : cams.velocity(x, x + step);
        out[n] = glm::vec2(uv);
      },
      256);
  return out;
}

std::unique_ptr<LineIntegrand> makeNormalIntegrand(std::shared_ptr<const scene::DenseGrid> transmittance,
                                                   const glm::dmat4& worldToIndex, const ViewFrame& view) {
  return std::make_unique<NormalIntegrand>(std::move(transmittance), worldToIndex, view);
}

std::unique_ptr<LineIntegrand> makeCurvatureIntegrand(std::shared_ptr<const scene::DenseGrid> filtered,
                                                      const glm::dmat4& worldToIndex) {
  return std::make_unique<CurvatureIntegrand>(std::move(filtered), worldToIndex);
}

std::unique_ptr<LineIntegrand> makeGeometryIntegrand(std::shared_ptr<const scene::DenseGrid> filtered,
                                                     const glm::dmat4& worldToIndex, const ViewFrame& view) {
  return std::make_unique<GeometryIntegrand>(std::move(filtered), worldToIndex, view);
}

std::unique_ptr<LineIntegrand> makeVelocityIntegrand(std::vector<glm::vec2> nodeVelocity, glm::ivec3 dims,
                                                     MotionCameras cams, std::vector<glm::dvec3> surfaceA,
                                                     std::vector<glm::dvec3> surfaceB, bool lastFrame) {
  return std::make_unique<VelocityIntegrand>(std::move(nodeVelocity), dims, std::move(cams), std::move(surfaceA),
                                             std::move(surfaceB), lastFrame);
}

}  // namespace plume::features
