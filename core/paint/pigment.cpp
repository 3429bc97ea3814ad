#include "paint/pigment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <glm/geometric.hpp>

#include "util/error.h"
#include "util/image.h"
#include "util/parallel.h"

namespace plume::embedded::resources {
std::string_view find(std::string_view name);
}

namespace plume::paint {
namespace {

// CIE 1931 2° standard observer x̄, ȳ, z̄, 380–730 nm every 10 nm (CIE 015:2004 tables).
constexpr float kCmf[kWavelengthCount][3] = {
    {0.001368f, 0.000039f, 0.006450f}, {0.004243f, 0.000120f, 0.020050f}, {0.014310f, 0.000396f, 0.067850f},
    {0.043510f, 0.001210f, 0.207400f}, {0.134380f, 0.004000f, 0.645600f}, {0.283900f, 0.011600f, 1.385600f},
    {0.348280f, 0.023000f, 1.747060f}, {0.336200f, 0.038000f, 1.772110f}, {0.290800f, 0.060000f, 1.669200f},
    {0.195360f, 0.090980f, 1.287640f}, {0.095640f, 0.139020f, 0.812950f}, {0.032010f, 0.208020f, 0.465180f},
    {0.004900f, 0.323000f, 0.272000f}, {0.009300f, 0.503000f, 0.158200f}, {0.063270f, 0.710000f, 0.078250f},
    {0.165500f, 0.862000f, 0.042160f}, {0.290400f, 0.954000f, 0.020300f}, {0.433450f, 0.994950f, 0.008750f},
    {0.594500f, 0.995000f, 0.003900f}, {0.762100f, 0.952000f, 0.002100f}, {0.916300f, 0.870000f, 0.001650f},
    {1.026300f, 0.757000f, 0.001100f}, {1.062200f, 0.631000f, 0.000800f}, {1.002600f, 0.503000f, 0.000340f},
    {0.854450f, 0.381000f, 0.000190f}, {0.642400f, 0.265000f, 0.000050f}, {0.447900f, 0.175000f, 0.000020f},
    {0.283500f, 0.107000f, 0.000000f}, {0.164900f, 0.061000f, 0.000000f}, {0.087400f, 0.032000f, 0.000000f},
    {0.046770f, 0.017000f, 0.000000f}, {0.022700f, 0.008210f, 0.000000f}, {0.011359f, 0.004102f, 0.000000f},
    {0.005790f, 0.002091f, 0.000000f}, {0.002899f, 0.001047f, 0.000000f}, {0.001440f, 0.000520f, 0.000000f}};

// CIE standard illuminant D65, relative spectral power, 380–730 nm every 10 nm.
constexpr float kD65[kWavelengthCount] = {
    49.9755f, 54.6482f, 82.7549f, 91.4860f, 93.4318f, 86.6823f, 104.865f, 117.008f, 117.812f,
    114.861f, 115.923f, 108.811f, 109.354f, 107.802f, 104.790f, 107.689f, 104.405f, 104.046f,
    100.000f, 96.3342f, 95.7880f, 88.6856f, 90.0062f, 89.5991f, 87.6987f, 83.2886f, 83.6992f,
    80.0268f, 80.2146f, 82.2778f, 78.2842f, 69.7213f, 71.6091f, 74.3490f, 61.6040f, 69.8856f};

// XYZ (D65) → linear sRGB (IEC 61966-2-1).
constexpr double kXyzToSrgb[3][3] = {
    {3.2404542, -1.5371385, -0.4985314}, {-0.9692660, 1.8760108, 0.0415560}, {0.0556434, -0.2040259, 1.0572252}};

constexpr float kSEpsilon = 1e-9f;

float logistic(float x) {
  return 1.0f / (1.0f + std::exp(-x));
}
float gaussian(float x, float mu, float sigma) {
  return std::exp(-0.5f * (x - mu) * (x - mu) / (sigma * sigma));
}

// sRGB encoding (extended: linear below the toe, the power law above 1) and its derivative.
float encodeSrgb(float v) {
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}
float encodeSrgbSlope(float v) {
  return v <= 0.0031308f ? 12.92f : 1.055f / 2.4f * std::pow(v, 1.0f / 2.4f - 1.0f);
}

// Euclidean projection onto the probability simplex (Duchi et al. 2008).
std::array<float, 4> projectSimplex(std::array<double, 4> v) {
  std::array<double, 4> u = v;
  std::sort(u.begin(), u.end(), std::greater<>());
  double cumulative = 0.0, theta = 0.0;
  for (int i = 0; i < 4; ++i) {
    cumulative += u[i];
    const double t = (cumulative - 1.0) / (i + 1);
    if (u[i] - t > 0.0) theta = t;
  }
  std::array<float, 4> c{};
  for (int i = 0; i < 4; ++i) c[i] = float(std::max(v[i] - theta, 0.0));
  return c;
}

}  // namespace

PigmentLatent lerp(const PigmentLatent& a, const PigmentLatent& b, float t) {
  PigmentLatent z{};
  for (int i = 0; i < 4; ++i) z.c[i] = (1.0f - t) * a.c[i] + t * b.c[i];
  for (int i = 0; i < 3; ++i) z.residual[i] = (1.0f - t) * a.residual[i] + t * b.residual[i];
  return z;
}

float kmReflectance(float absorption, float scattering) {
  const float q = absorption / scattering;
  return 1.0f / (1.0f + q + std::sqrt(q * q + 2.0f * q));
}

float saundersonCorrection(float rInf, float k1, float k2) {
  return k1 + (1.0f - k1) * (1.0f - k2) * rInf / (1.0f - k2 * rInf);
}

std::array<Pigment, kPigmentCount> standardPigments() {
  std::array<Pigment, kPigmentCount> p;
  p[0].name = "titanium white";
  p[1].name = "phthalo blue";
  p[2].name = "quinacridone magenta";
  p[3].name = "hansa yellow";
  for (int l = 0; l < kWavelengthCount; ++l) {
    const float w = kWavelengthMin + kWavelengthStep * float(l);
    // White: strong flat scattering, a trace of absorption rising into the violet.
    p[0].absorption[l] = 2e-5f + 0.01f * logistic((400.0f - w) / 8.0f);
    p[0].scattering[l] = 1.0f;
    // Cyan-blue: absorbs orange and red, a little of the green.
    p[1].absorption[l] = 0.003f + 7.0f * logistic((w - 600.0f) / 12.0f) + 0.1f * gaussian(w, 550.0f, 25.0f);
    p[1].scattering[l] = 0.12f;
    // Magenta: absorbs the green band, transmits violet-blue and red.
    p[2].absorption[l] = 0.003f + 6.0f * gaussian(w, 545.0f, 26.0f) + 0.05f * logistic((420.0f - w) / 10.0f);
    p[2].scattering[l] = 0.12f;
    // Yellow: absorbs below ≈ 490 nm.
    p[3].absorption[l] = 0.002f + 7.0f * logistic((485.0f - w) / 9.0f);
    p[3].scattering[l] = 0.12f;
  }
  return p;
}

const PigmentModel& PigmentModel::standard() {
  static const PigmentModel model = [] {
    const std::string_view table = embedded::resources::find(kStandardTableResource);
    return table.empty() ? PigmentModel(standardPigments()) : PigmentModel(standardPigments(), table);
  }();
  return model;
}

PigmentModel::PigmentModel(std::array<Pigment, kPigmentCount> pigments) : pigments_(std::move(pigments)) {
  setUpSpectra();
  solveTable();
}

PigmentModel::PigmentModel(std::array<Pigment, kPigmentCount> pigments, std::string_view table)
    : pigments_(std::move(pigments)) {
  constexpr std::size_t nodes = std::size_t(kTableSize) * kTableSize * kTableSize;
  if (table.size() != nodes * 8)
    throw InputError(fmt::format("pigment encode table has {} bytes, expected {}", table.size(), nodes * 8),
                     {.key = "pigment_table"});
  setUpSpectra();
  table_.resize(nodes);
  for (std::size_t i = 0; i < nodes; ++i)
    for (int p = 0; p < 4; ++p) {
      const auto lo = std::uint8_t(table[i * 8 + 2 * p]), hi = std::uint8_t(table[i * 8 + 2 * p + 1]);
      table_[i][p] = float(unsigned(lo) | unsigned(hi) << 8) / 65535.0f;
    }
}

std::string PigmentModel::encodedTable() const {
  std::string out(table_.size() * 8, '\0');
  for (std::size_t i = 0; i < table_.size(); ++i)
    for (int p = 0; p < 4; ++p) {
      const auto v = unsigned(std::lround(std::clamp(table_[i][p], 0.0f, 1.0f) * 65535.0f));
      out[i * 8 + 2 * p] = char(v & 0xff);
      out[i * 8 + 2 * p + 1] = char(v >> 8);
    }
  return out;
}

void PigmentModel::setUpSpectra() {
  // Spectral weights: XYZ = Σ cmf·D65·R / Σ ȳ·D65, then linear sRGB, then white-balanced so that R ≡ 1 → (1,1,1).
  double norm = 0.0;
  for (int l = 0; l < kWavelengthCount; ++l) norm += double(kCmf[l][1]) * kD65[l];
  std::array<std::array<double, 3>, kWavelengthCount> rgb{};
  std::array<double, 3> white{};
  for (int l = 0; l < kWavelengthCount; ++l) {
    for (int r = 0; r < 3; ++r) {
      double v = 0.0;
      for (int x = 0; x < 3; ++x) v += kXyzToSrgb[r][x] * kCmf[l][x] * kD65[l] / norm;
      rgb[l][r] = v;
      white[r] += v;
    }
  }
  for (int l = 0; l < kWavelengthCount; ++l)
    toRgb_[l] = glm::vec3(float(rgb[l][0] / white[0]), float(rgb[l][1] / white[1]), float(rgb[l][2] / white[2]));
  for (int l = 0; l < kWavelengthCount; ++l) {
    for (int i = 0; i < kPigmentCount; ++i) {
      absorption_[i][l] = pigments_[i].absorption[l];
      scattering_[i][l] = pigments_[i].scattering[l];
    }
    for (int ch = 0; ch < 3; ++ch) toRgbLanes_[ch][l] = toRgb_[l][ch];
  }
}

glm::vec3 PigmentModel::mixtureRgb(const float c[4], glm::vec3* jacobian) const {
  // Four wavelengths at a time (SSE2 where available, the same operations lane by lane
  // otherwise); the sums over wavelengths are kept per lane and added up as (l0 + l1) + (l2 + l3).
  constexpr float k1 = kSaundersonK1, k2 = kSaundersonK2, a = (1.0f - k1) * (1.0f - k2);
  const float cc[4] = {std::max(c[0], 0.0f), std::max(c[1], 0.0f), std::max(c[2], 0.0f), std::max(c[3], 0.0f)};
  alignas(16) float rgbLanes[3][4] = {};
  alignas(16) float jacLanes[4][3][4] = {};
#if defined(__SSE2__)
  const __m128 vc[4] = {_mm_set1_ps(cc[0]), _mm_set1_ps(cc[1]), _mm_set1_ps(cc[2]), _mm_set1_ps(cc[3])};
  const __m128 one = _mm_set1_ps(1.0f), two = _mm_set1_ps(2.0f), vk1 = _mm_set1_ps(k1), vk2 = _mm_set1_ps(k2),
               va = _mm_set1_ps(a), eps = _mm_set1_ps(kSEpsilon), rootFloor = _mm_set1_ps(1e-6f);
  __m128 acc[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  __m128 jacc[4][3];
  for (auto& row : jacc)
    for (auto& v : row) v = _mm_setzero_ps();
  for (int l = 0; l < kWavelengthCount; l += 4) {
    __m128 k = _mm_mul_ps(vc[0], _mm_load_ps(&absorption_[0][l]));
    __m128 s = _mm_mul_ps(vc[0], _mm_load_ps(&scattering_[0][l]));
    for (int i = 1; i < 4; ++i) {
      k = _mm_add_ps(k, _mm_mul_ps(vc[i], _mm_load_ps(&absorption_[i][l])));
      s = _mm_add_ps(s, _mm_mul_ps(vc[i], _mm_load_ps(&scattering_[i][l])));
    }
    s = _mm_add_ps(s, eps);
    const __m128 q = _mm_div_ps(k, s);
    const __m128 root = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(q, q), _mm_mul_ps(two, q)));
    const __m128 rInf = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(one, q), root));
    const __m128 denom = _mm_sub_ps(one, _mm_mul_ps(vk2, rInf));
    const __m128 r = _mm_add_ps(vk1, _mm_div_ps(_mm_mul_ps(va, rInf), denom));
    for (int ch = 0; ch < 3; ++ch) acc[ch] = _mm_add_ps(acc[ch], _mm_mul_ps(_mm_load_ps(&toRgbLanes_[ch][l]), r));
    if (jacobian) {
      const __m128 dRdRinf = _mm_div_ps(va, _mm_mul_ps(denom, denom));
      const __m128 dRinfdq = _mm_mul_ps(
          _mm_sub_ps(_mm_setzero_ps(), _mm_add_ps(one, _mm_div_ps(_mm_add_ps(q, one), _mm_max_ps(root, rootFloor)))),
          _mm_mul_ps(rInf, rInf));
      const __m128 common = _mm_div_ps(_mm_mul_ps(dRdRinf, dRinfdq), s);
      for (int i = 0; i < 4; ++i) {
        const __m128 t = _mm_mul_ps(
            common, _mm_sub_ps(_mm_load_ps(&absorption_[i][l]), _mm_mul_ps(q, _mm_load_ps(&scattering_[i][l]))));
        for (int ch = 0; ch < 3; ++ch)
          jacc[i][ch] = _mm_add_ps(jacc[i][ch], _mm_mul_ps(_mm_load_ps(&toRgbLanes_[ch][l]), t));
      }
    }
  }
  for (int ch = 0; ch < 3; ++ch) _mm_store_ps(rgbLanes[ch], acc[ch]);
  if (jacobian)
    for (int i = 0; i < 4; ++i)
      for (int ch = 0; ch < 3; ++ch) _mm_store_ps(jacLanes[i][ch], jacc[i][ch]);
#else
  for (int l0 = 0; l0 < kWavelengthCount; l0 += 4)
    for (int lane = 0; lane < 4; ++lane) {
      const int l = l0 + lane;
      float k = cc[0] * absorption_[0][l], s = cc[0] * scattering_[0][l];
      for (int i = 1; i < 4; ++i) k = k + cc[i] * absorption_[i][l], s = s + cc[i] * scattering_[i][l];
      s = s + kSEpsilon;
      const float q = k / s;
      const float root = std::sqrt(q * q + 2.0f * q);
      const float rInf = 1.0f / ((1.0f + q) + root);
      const float denom = 1.0f - k2 * rInf;
      const float r = k1 + (a * rInf) / denom;
      for (int ch = 0; ch < 3; ++ch) rgbLanes[ch][lane] += toRgbLanes_[ch][l] * r;
      if (jacobian) {
        const float dRdRinf = a / (denom * denom);
        const float dRinfdq = (0.0f - (1.0f + (q + 1.0f) / std::max(root, 1e-6f))) * (rInf * rInf);
        const float common = (dRdRinf * dRinfdq) / s;
        for (int i = 0; i < 4; ++i) {
          const float t = common * (absorption_[i][l] - q * scattering_[i][l]);
          for (int ch = 0; ch < 3; ++ch) jacLanes[i][ch][lane] += toRgbLanes_[ch][l] * t;
        }
      }
    }
#endif
  auto total = [](const float(&v)[4]) { return (v[0] + v[1]) + (v[2] + v[3]); };
  if (jacobian)
    for (int i = 0; i < 4; ++i)
      jacobian[i] = c[i] < 0.0f ? glm::vec3(0.0f)
                                : glm::vec3(total(jacLanes[i][0]), total(jacLanes[i][1]), total(jacLanes[i][2]));
  return {total(rgbLanes[0]), total(rgbLanes[1]), total(rgbLanes[2])};
}

std::array<float, kWavelengthCount> PigmentModel::mixtureReflectance(const float c[4]) const {
  std::array<float, kWavelengthCount> out{};
  for (int l = 0; l < kWavelengthCount; ++l) {
    float k = 0.0f, s = kSEpsilon;
    for (int i = 0; i < 4; ++i) {
      k += std::max(c[i], 0.0f) * pigments_[i].absorption[l];
      s += std::max(c[i], 0.0f) * pigments_[i].scattering[l];
    }
    out[l] = saundersonCorrection(kmReflectance(k, s), kSaundersonK1, kSaundersonK2);
  }
  return out;
}

glm::vec3 PigmentModel::decode(const PigmentLatent& z) const {
  return mixtureRgb(z.c) + glm::vec3(z.residual[0], z.residual[1], z.residual[2]);
}

glm::vec3 PigmentModel::mix(glm::vec3 a, glm::vec3 b, float t) const {
  return decode(lerp(encode(a), encode(b), t));
}

PigmentLatent PigmentModel::encode(glm::vec3 linearRgb) const {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(linearRgb[i])) linearRgb[i] = 0.0f;
  constexpr int n = kTableSize;
  int base[3];
  float frac[3];
  for (int i = 0; i < 3; ++i) {
    const float g = std::clamp(encodeSrgb(std::clamp(linearRgb[i], 0.0f, 1.0f)), 0.0f, 1.0f) * float(n - 1);
    base[i] = std::min(int(g), n - 2);
    frac[i] = g - float(base[i]);
  }
  PigmentLatent z{};
  for (int corner = 0; corner < 8; ++corner) {
    float w = 1.0f;
    int idx[3];
    for (int i = 0; i < 3; ++i) {
      const int bit = (corner >> i) & 1;
      idx[i] = base[i] + bit;
      w *= bit ? frac[i] : 1.0f - frac[i];
    }
    const auto& entry = table_[(std::size_t(idx[2]) * n + idx[1]) * n + idx[0]];
    for (int p = 0; p < 4; ++p) z.c[p] += w * entry[p];
  }
  const float sum = z.c[0] + z.c[1] + z.c[2] + z.c[3];
  for (int p = 0; p < 4; ++p) z.c[p] /= sum;
  const glm::vec3 km = mixtureRgb(z.c);
  for (int i = 0; i < 3; ++i) z.residual[i] = linearRgb[i] - km[i];
  return z;
}

std::array<float, 4> PigmentModel::tableEntry(int i, int j, int k) const {
  return table_[(std::size_t(k) * kTableSize + j) * kTableSize + i];
}

std::array<float, 4> PigmentModel::solveConcentrations(glm::vec3 linearRgb, std::array<float, 4> start) const {
  // Projected Levenberg–Marquardt on the simplex, fitting sRGB-encoded colours.
  glm::vec3 target;
  for (int i = 0; i < 3; ++i) target[i] = encodeSrgb(linearRgb[i]);
  auto cost = [&](const std::array<float, 4>& c, glm::vec3* f, glm::vec3* jac) {
    const glm::vec3 rgb = mixtureRgb(c.data(), jac);
    double e = 0.0;
    for (int i = 0; i < 3; ++i) {
      const float d = encodeSrgb(rgb[i]) - target[i];
      if (f) (*f)[i] = d;
      if (jac) {
        const float slope = encodeSrgbSlope(rgb[i]);
        for (int p = 0; p < 4; ++p) jac[p][i] *= slope;
      }
      e += double(d) * d;
    }
    return e;
  };
  std::array<float, 4> c = start;
  double mu = 1e-3;
  for (int iteration = 0; iteration < 30; ++iteration) {
    glm::vec3 f, jac[4];
    const double e = cost(c, &f, jac);
    double A[4][5];
    for (int p = 0; p < 4; ++p) {
      for (int q = 0; q < 4; ++q) A[p][q] = double(glm::dot(jac[p], jac[q])) + 1.0 + (p == q ? mu : 0.0);
      A[p][4] = -(double(glm::dot(jac[p], f)) + (c[0] + c[1] + c[2] + c[3] - 1.0));
    }
    for (int p = 0; p < 4; ++p) {  // Gaussian elimination (A is symmetric positive definite)
      for (int q = p + 1; q < 4; ++q) {
        const double m = A[q][p] / A[p][p];
        for (int r = p; r < 5; ++r) A[q][r] -= m * A[p][r];
      }
    }
    double delta[4];
    for (int p = 3; p >= 0; --p) {
      double v = A[p][4];
      for (int q = p + 1; q < 4; ++q) v -= A[p][q] * delta[q];
      delta[p] = v / A[p][p];
    }
    std::array<double, 4> moved;
    for (int p = 0; p < 4; ++p) moved[p] = c[p] + delta[p];
    const std::array<float, 4> next = projectSimplex(moved);
    const double eNext = cost(next, nullptr, nullptr);
    double step = 0.0;
    for (int p = 0; p < 4; ++p) step = std::max(step, double(std::abs(next[p] - c[p])));
    if (eNext < e) {
      c = next;
      mu = std::max(mu * 0.3, 1e-7);
    } else {
      mu *= 10.0;
    }
    if (step < 1e-6 || mu > 1e6) break;
  }
  return c;
}

void PigmentModel::solveTable() {
  constexpr int n = kTableSize;
  // Starting points: a lattice over the simplex (steps of 1/8), nearest in sRGB-encoded colour.
  std::vector<std::array<float, 4>> lattice;
  std::vector<glm::vec3> latticeColor;
  for (int a = 0; a <= 8; ++a)
    for (int b = 0; a + b <= 8; ++b)
      for (int d = 0; a + b + d <= 8; ++d) {
        const std::array<float, 4> c{a / 8.0f, b / 8.0f, d / 8.0f, (8 - a - b - d) / 8.0f};
        const glm::vec3 rgb = mixtureRgb(c.data());
        lattice.push_back(c);
        latticeColor.push_back(glm::vec3(encodeSrgb(rgb.r), encodeSrgb(rgb.g), encodeSrgb(rgb.b)));
      }
  table_.assign(std::size_t(n) * n * n, {});
  RunContext ctx;
  parallelFor(ctx, 0, std::int64_t(n) * n, [&](std::int64_t row) {
    const int i = int(row % n), j = int(row / n);
    std::array<float, 4> previous{};
    for (int k = 0; k < n; ++k) {
      const glm::vec3 enc(i / float(n - 1), j / float(n - 1), k / float(n - 1));
      const glm::vec3 linear(srgbToLinear(enc.r), srgbToLinear(enc.g), srgbToLinear(enc.b));
      auto err = [&](const std::array<float, 4>& x) {
        const glm::vec3 m = mixtureRgb(x.data());
        const glm::vec3 d = glm::vec3(encodeSrgb(m.r), encodeSrgb(m.g), encodeSrgb(m.b)) - enc;
        return glm::dot(d, d);
      };
      // Warm start from the previous node along b; the lattice's nearest start too unless that fits.
      std::array<float, 4> c{};
      float cError = 1e30f;
      if (k > 0) c = solveConcentrations(linear, previous), cError = err(c);
      if (cError > 1e-5f) {
        std::size_t best = 0;
        float bestDistance = 1e30f;
        for (std::size_t s = 0; s < lattice.size(); ++s) {
          const glm::vec3 d = latticeColor[s] - enc;
          const float distance = glm::dot(d, d);
          if (distance < bestDistance) bestDistance = distance, best = s;
        }
        const std::array<float, 4> cold = solveConcentrations(linear, lattice[best]);
        if (err(cold) < cError) c = cold;
      }
      table_[(std::size_t(k) * n + j) * n + i] = c;
      previous = c;
    }
  });
}

std::string PigmentModel::glslDecode() const {
  std::string s = "// Kubelka-Munk pigment decode generated by plume::paint::PigmentModel::glslDecode().\n";
  auto vec4Table = [&](const char* name, auto member) {
    s += fmt::format("const vec4 {}[{}] = vec4[{}](\n", name, kWavelengthCount, kWavelengthCount);
    for (int l = 0; l < kWavelengthCount; ++l)
      s += fmt::format("  vec4({:.9g}, {:.9g}, {:.9g}, {:.9g}){}\n", (pigments_[0].*member)[l],
                       (pigments_[1].*member)[l], (pigments_[2].*member)[l], (pigments_[3].*member)[l],
                       l + 1 < kWavelengthCount ? "," : "");
    s += ");\n";
  };
  vec4Table("PIGMENT_K", &Pigment::absorption);
  vec4Table("PIGMENT_S", &Pigment::scattering);
  s += fmt::format("const vec3 PIGMENT_RGB[{}] = vec3[{}](\n", kWavelengthCount, kWavelengthCount);
  for (int l = 0; l < kWavelengthCount; ++l)
    s += fmt::format("  vec3({:.9g}, {:.9g}, {:.9g}){}\n", toRgb_[l].r, toRgb_[l].g, toRgb_[l].b,
                     l + 1 < kWavelengthCount ? "," : "");
  s += ");\n";
  s += fmt::format(
      "float pigmentKmReflectance(float k, float s) {{\n"
      "  float q = k / s;\n"
      "  return 1.0 / (1.0 + q + sqrt(q * q + 2.0 * q));\n"
      "}}\n"
      "vec3 pigmentDecode(vec4 c, vec3 residual) {{\n"
      "  c = max(c, vec4(0.0));\n"
      "  const float k1 = {:.9g};\n"
      "  const float k2 = {:.9g};\n"
      "  const float a = {:.9g};\n"
      "  vec3 rgb = vec3(0.0);\n"
      "  for (int l = 0; l < {}; ++l) {{\n"
      "    vec4 K = PIGMENT_K[l];\n"
      "    vec4 S = PIGMENT_S[l];\n"
      "    float k = c.x * K.x + c.y * K.y + c.z * K.z + c.w * K.w;\n"
      "    float s = c.x * S.x + c.y * S.y + c.z * S.z + c.w * S.w + {:.9g};\n"
      "    float rInf = pigmentKmReflectance(k, s);\n"
      "    rgb += PIGMENT_RGB[l] * (k1 + a * rInf / (1.0 - k2 * rInf));\n"
      "  }}\n"
      "  return rgb + residual;\n"
      "}}\n",
      kSaundersonK1, kSaundersonK2, (1.0f - kSaundersonK1) * (1.0f - kSaundersonK2), kWavelengthCount, kSEpsilon);
  return s;
}

}  // namespace plume::paint
