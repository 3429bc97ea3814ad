#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "paint/pigment.h"
#include "util/error.h"
#include "util/image.h"

using namespace plume;
using paint::PigmentModel;

namespace {
glm::vec3 fromSrgb(float r, float g, float b) {
  return {srgbToLinear(r), srgbToLinear(g), srgbToLinear(b)};
}
bool finite(glm::vec3 v) {
  return std::isfinite(v.r) && std::isfinite(v.g) && std::isfinite(v.b);
}
float maxAbs(glm::vec3 v) {
  return std::max({std::abs(v.r), std::abs(v.g), std::abs(v.b)});
}
/// Hue angle in degrees of a linear RGB colour (HSV hue of the sRGB-encoded values).
float hueDegrees(glm::vec3 linear) {
  const glm::vec3 c(linearToSrgb(std::clamp(linear.r, 0.f, 1.f)), linearToSrgb(std::clamp(linear.g, 0.f, 1.f)),
                    linearToSrgb(std::clamp(linear.b, 0.f, 1.f)));
  const float mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b}), d = mx - mn;
  if (d <= 0.0f) return -1.0f;
  float h = mx == c.r ? std::fmod((c.g - c.b) / d, 6.0f) : mx == c.g ? (c.b - c.r) / d + 2.0f : (c.r - c.g) / d + 4.0f;
  h *= 60.0f;
  return h < 0.0f ? h + 360.0f : h;
}
}  // namespace

TEST_CASE("Kubelka-Munk reflectance matches the textbook formula") {
  // R∞ = 1 + K/S − sqrt((K/S)² + 2K/S), by hand: q = 1 → 2 − √3; q = 0.5 → 1.5 − √1.25; q = 0 → 1.
  CHECK(paint::kmReflectance(1.0f, 1.0f) == doctest::Approx(2.0 - std::sqrt(3.0)).epsilon(1e-6));
  CHECK(paint::kmReflectance(0.5f, 1.0f) == doctest::Approx(1.5 - std::sqrt(1.25)).epsilon(1e-6));
  CHECK(paint::kmReflectance(2.0f, 4.0f) == doctest::Approx(1.5 - std::sqrt(1.25)).epsilon(1e-6));
  CHECK(paint::kmReflectance(0.0f, 1.0f) == doctest::Approx(1.0));
  // Strong absorption: R∞ → 1/(2q) without cancellation (q = 1e4: 1/(1 + q + sqrt(q² + 2q)) ≈ 4.99975e-5).
  CHECK(paint::kmReflectance(1e4f, 1.0f) == doctest::Approx(4.99975e-5).epsilon(1e-4));
  // Saunderson: R∞ = 1 stays 1, R∞ = 0 gives k1, and a hand value.
  CHECK(paint::saundersonCorrection(1.0f, 0.04f, 0.6f) == doctest::Approx(1.0));
  CHECK(paint::saundersonCorrection(0.0f, 0.04f, 0.6f) == doctest::Approx(0.04));
  CHECK(paint::saundersonCorrection(0.5f, 0.04f, 0.6f) == doctest::Approx(0.04 + 0.96 * 0.4 * 0.5 / 0.7));
}

TEST_CASE("the spectral integration is white-balanced and the pure white reflector is (1,1,1)") {
  const auto& model = PigmentModel::standard();
  glm::vec3 white(0.0f);
  for (const auto& w : model.spectralToRgb()) white += w;
  CHECK(maxAbs(white - glm::vec3(1.0f)) < 1e-5f);
  const float none[4] = {0, 0, 0, 0};
  CHECK(maxAbs(model.mixtureRgb(none) - glm::vec3(1.0f)) < 1e-4f);
  // Masstones: the white pigment is near white, the others are coloured as named.
  const float w[4] = {1, 0, 0, 0}, b[4] = {0.5f, 0.5f, 0, 0}, m[4] = {0.5f, 0, 0.5f, 0}, y[4] = {0.5f, 0, 0, 0.5f};
  CHECK(model.mixtureRgb(w).g > 0.9f);
  const glm::vec3 blue = model.mixtureRgb(b), magenta = model.mixtureRgb(m), yellow = model.mixtureRgb(y);
  CHECK(blue.b > blue.r);
  CHECK(magenta.r > magenta.g);
  CHECK(magenta.b > magenta.g);
  CHECK(yellow.r > yellow.b);
  CHECK(yellow.g > yellow.b);
}

TEST_CASE("encode/decode round trip over a grid of sRGB colours") {
  const auto& model = PigmentModel::standard();
  float worst = 0.0f;
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 12; ++j)
      for (int k = 0; k <= 12; ++k) {
        const glm::vec3 x = fromSrgb(i / 12.0f, j / 12.0f, k / 12.0f);
        const paint::PigmentLatent z = model.encode(x);
        float sum = 0.0f;
        for (float c : z.c) {
          CHECK(c >= 0.0f);
          sum += c;
        }
        CHECK(sum == doctest::Approx(1.0f).epsilon(1e-5));
        worst = std::max(worst, maxAbs(model.decode(z) - x));
      }
  MESSAGE("round trip max error " << worst);
  CHECK(worst < 1e-5f);
}

TEST_CASE("mixing identities") {
  const auto& model = PigmentModel::standard();
  const glm::vec3 white(1.0f), a = fromSrgb(0.8f, 0.2f, 0.1f), b = fromSrgb(0.1f, 0.3f, 0.9f);
  CHECK(maxAbs(model.mix(white, white, 0.5f) - white) < 1e-5f);
  CHECK(maxAbs(model.mix(a, a, 0.37f) - a) < 1e-5f);
  CHECK(maxAbs(model.mix(a, b, 0.0f) - a) < 1e-5f);
  CHECK(maxAbs(model.mix(a, b, 1.0f) - b) < 1e-5f);
}

TEST_CASE("blue and yellow mix to green, unlike an RGB lerp") {
  const auto& model = PigmentModel::standard();
  // spectral.js 3.0.0 (the oracle, docs/pigments.md) mixes #002185 + #FCD200 to #3D933E (hue 122°).
  const glm::vec3 blue = fromSrgb(0, 33 / 255.0f, 133 / 255.0f), yellow = fromSrgb(252 / 255.0f, 210 / 255.0f, 0);
  const glm::vec3 mixed = model.mix(blue, yellow, 0.5f);
  const glm::vec3 lerped = 0.5f * (blue + yellow);
  const float hue = hueDegrees(mixed);
  MESSAGE("KM mix hue " << hue << "°, RGB lerp hue " << hueDegrees(lerped) << "°");
  CHECK(hue > 80.0f);
  CHECK(hue < 170.0f);
  CHECK(mixed.g > mixed.r);
  CHECK(mixed.g > mixed.b);
  CHECK_FALSE((lerped.g > lerped.r && lerped.g > lerped.b));  // the lerp is a grey-pink, not green
  // The pure sRGB primaries too.
  const glm::vec3 pure = model.mix(glm::vec3(0, 0, 1), glm::vec3(1, 1, 0), 0.5f);
  CHECK(pure.g > pure.r);
  CHECK(pure.g > pure.b);
}

TEST_CASE("numerical extremes stay finite and round-trip") {
  const auto& model = PigmentModel::standard();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const glm::vec3 cases[] = {{0, 0, 0},
                             {1, 1, 1},
                             {1, 0, 0},
                             {0, 1, 0},
                             {0, 0, 1},
                             {1, 1, 0},
                             {0, 1, 1},
                             {1, 0, 1},
                             {-0.01f, 0.5f, 1.02f},
                             {1.1f, -0.1f, 0.0f},
                             {1e-7f, 1e-7f, 1e-7f}};
  for (glm::vec3 x : cases) {
    const paint::PigmentLatent z = model.encode(x);
    CHECK(finite(model.decode(z)));
    CHECK(maxAbs(model.decode(z) - x) < 1e-5f);
    CHECK(finite(model.mix(x, glm::vec3(0.2f, 0.4f, 0.6f), 0.5f)));
  }
  // Non-finite input is treated as 0 (documented), never propagated.
  CHECK(finite(model.decode(model.encode({nan, 0.5f, 0.5f}))));
  CHECK(maxAbs(model.decode(model.encode({nan, 0.5f, 0.5f})) - glm::vec3(0, 0.5f, 0.5f)) < 1e-5f);
  // Unnormalised and negative concentrations decode finitely.
  paint::PigmentLatent z{{-1.0f, 2.0f, 0.0f, 0.0f}, {0, 0, 0}};
  CHECK(finite(model.decode(z)));
  paint::PigmentLatent zero{{0, 0, 0, 0}, {0, 0, 0}};
  CHECK(maxAbs(model.decode(zero) - glm::vec3(1.0f)) < 1e-4f);
}

TEST_CASE("residuals are small over the sRGB cube (the primaries cover it)") {
  const auto& model = PigmentModel::standard();
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j)
      for (int k = 0; k <= 8; ++k) {
        const auto z = model.encode(fromSrgb(i / 8.0f, j / 8.0f, k / 8.0f));
        sum += std::sqrt(z.residual[0] * z.residual[0] + z.residual[1] * z.residual[1] + z.residual[2] * z.residual[2]);
        ++count;
      }
  MESSAGE("mean |residual| " << sum / count);
  CHECK(sum / count < 0.15);
}

TEST_CASE("the Jacobian of the mixture matches finite differences") {
  const auto& model = PigmentModel::standard();
  const float c[4] = {0.4f, 0.2f, 0.1f, 0.3f};
  glm::vec3 jac[4];
  model.mixtureRgb(c, jac);
  for (int i = 0; i < 4; ++i) {
    float lo[4] = {c[0], c[1], c[2], c[3]}, hi[4] = {c[0], c[1], c[2], c[3]};
    lo[i] -= 1e-3f;
    hi[i] += 1e-3f;
    const glm::vec3 fd = (model.mixtureRgb(hi) - model.mixtureRgb(lo)) / 2e-3f;
    CHECK(maxAbs(fd - jac[i]) < 2e-3f + 0.02f * maxAbs(fd));
  }
}

TEST_CASE("the GLSL decode has the tables and the entry point") {
  const std::string glsl = PigmentModel::standard().glslDecode();
  CHECK(glsl.find("vec3 pigmentDecode(vec4 c, vec3 residual)") != std::string::npos);
  CHECK(glsl.find("PIGMENT_K[36]") != std::string::npos);
  CHECK(glsl.find("PIGMENT_RGB[36]") != std::string::npos);
  CHECK(glsl.find("nan") == std::string::npos);
}

TEST_CASE("the embedded standard encode table is a fresh solve of the standard pigments") {
  const auto& shipped = PigmentModel::standard();
  const PigmentModel fresh(paint::standardPigments());
  constexpr int n = PigmentModel::kTableSize;
  float worst = 0.0f, quantisation = 0.0f;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto a = shipped.tableEntry(i, j, k), b = fresh.tableEntry(i, j, k);
        for (int p = 0; p < 4; ++p) {
          worst = std::max(worst, std::abs(a[p] - b[p]));
          // standard() took the table from the resource: every entry is a multiple of 1/65535.
          quantisation = std::max(quantisation, std::abs(a[p] * 65535.0f - std::round(a[p] * 65535.0f)));
        }
      }
  MESSAGE("max |shipped − fresh| concentration " << worst);
  CHECK(worst < 1e-4f);
  CHECK(quantisation < 0.02f);
  // The byte form round-trips to within the quantisation, and a wrong size is refused.
  const PigmentModel reloaded(paint::standardPigments(), fresh.encodedTable());
  for (int p = 0; p < 4; ++p)
    CHECK(std::abs(reloaded.tableEntry(5, 17, 30)[p] - fresh.tableEntry(5, 17, 30)[p]) < 8e-6f);
  CHECK_THROWS_AS(PigmentModel(paint::standardPigments(), std::string_view("short")), InputError);
}
