#include "features/radiance.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/constants.hpp>

namespace plume::features {

namespace {

constexpr double kMaxKelvin = 1e6;

/// Coefficients of Cycles' blackbody fit: R and G as a/T + bT + c, B as ((aT + b)T + c)T + d,
/// on the temperature intervals split at 965, 1167, 1449, 1902, 3315 and 6365 K.
constexpr double kBlackbodyR[7][3] = {
    {1.61919106e+03, -2.05010916e-03, 5.02995757e+00}, {2.48845471e+03, -1.11330907e-03, 3.22621544e+00},
    {3.34143193e+03, -4.86551192e-04, 1.76486769e+00}, {4.09461742e+03, -1.27446582e-04, 7.25731635e-01},
    {4.67028036e+03, 2.91258199e-05, 1.26703442e-01},  {4.59509185e+03, 2.87495649e-05, 1.50345020e-01},
    {3.78717450e+03, 9.35907826e-06, 3.99075871e-01}};
constexpr double kBlackbodyG[7][3] = {
    {-4.88999748e+02, 6.04330754e-04, -7.55807526e-02}, {-7.55994277e+02, 3.16730098e-04, 4.78306139e-01},
    {-1.02363977e+03, 1.20223470e-04, 9.36662319e-01},  {-1.26571316e+03, 4.87340896e-06, 1.27054498e+00},
    {-1.42529332e+03, -4.01150431e-05, 1.43972784e+00}, {-1.17554822e+03, -2.16378048e-05, 1.30408023e+00},
    {-5.00799571e+02, -4.59832026e-06, 1.09098763e+00}};
constexpr double kBlackbodyB[7][4] = {{5.96945309e-11, -4.85742887e-08, -9.70622247e-05, -4.07936148e-03},
                                      {2.40430366e-11, 5.55021075e-08, -1.98503712e-04, 2.89312858e-02},
                                      {-1.40949732e-11, 1.89878968e-07, -3.56632824e-04, 9.10767778e-02},
                                      {-3.61460868e-11, 2.84822009e-07, -4.93211319e-04, 1.56723440e-01},
                                      {-1.97075738e-11, 1.75359352e-07, -2.50542825e-04, -2.22783266e-02},
                                      {-1.61997957e-13, -1.64216008e-08, 3.86216271e-04, -7.38077418e-01},
                                      {6.72650283e-13, -2.73078809e-08, 4.24098264e-04, -7.52335691e-01}};

double labF(double t) {
  constexpr double delta = 6.0 / 29.0;
  return t > delta * delta * delta ? std::cbrt(t) : t / (3.0 * delta * delta) + 4.0 / 29.0;
}

}  // namespace

double phaseTwoLobe(const scene::Medium& medium, double cosTheta) {
  double p1 = scene::phaseHG(medium.g1, cosTheta);
  if (medium.gBlend <= 0.0) return p1;
  return (1.0 - medium.gBlend) * p1 + medium.gBlend * scene::phaseHG(medium.g2, cosTheta);
}

double planckRadiance(double lambda, double kelvin) {
  if (!(kelvin > 0.0)) return 0.0;
  constexpr double h = 6.62607015e-34;
  constexpr double k = 1.380649e-23;
  constexpr double c = 2.99792458e8;
  double t = std::min(kelvin, kMaxKelvin);
  double x = h * c / (lambda * k * t);
  if (x > 700.0) return 0.0;
  double l5 = lambda * lambda * lambda * lambda * lambda;
  return 2.0 * h * c * c / l5 / std::expm1(x);
}

glm::dvec3 cyclesBlackbodyColor(double t) {
  glm::dvec3 rgb;
  if (t >= 12000.0) {
    rgb = {0.8262954810464208, 0.9945080501520986, 1.566307710274283};
  } else if (t < 800.0) {
    rgb = {5.413294490189271, -0.20319390035873933, -0.0822535242887164};
  } else {
    int i = t >= 6365.0   ? 6
            : t >= 3315.0 ? 5
            : t >= 1902.0 ? 4
            : t >= 1449.0 ? 3
            : t >= 1167.0 ? 2
            : t >= 965.0  ? 1
                          : 0;
    const double* r = kBlackbodyR[i];
    const double* g = kBlackbodyG[i];
    const double* b = kBlackbodyB[i];
    double inv = 1.0 / t;
    rgb = {r[0] * inv + r[1] * t + r[2], g[0] * inv + g[1] * t + g[2], ((b[0] * t + b[1]) * t + b[2]) * t + b[3]};
  }
  return glm::max(rgb, glm::dvec3(0.0));
}

glm::dvec3 cyclesBlackbodyEmission(double kelvin, double intensity) {
  double t = std::clamp(kelvin, 0.0, kMaxKelvin);
  double t2 = t * t;
  double weight = 5.670373e-8 * 1e-6 / glm::pi<double>() * (1.0 + intensity * (t2 * t2 - 1.0));
  if (!(weight > 1e-5)) return glm::dvec3(0.0);
  return weight * cyclesBlackbodyColor(t);
}

glm::dvec3 linearRgbToLab(const glm::dvec3& rgb) {
  glm::dvec3 c = glm::max(rgb, glm::dvec3(0.0));
  double x = 0.4124564 * c.r + 0.3575761 * c.g + 0.1804375 * c.b;
  double y = 0.2126729 * c.r + 0.7151522 * c.g + 0.0721750 * c.b;
  double z = 0.0193339 * c.r + 0.1191920 * c.g + 0.9503041 * c.b;
  double fx = labF(x / 0.95047), fy = labF(y), fz = labF(z / 1.08883);
  // L* written piecewise so that black gives exactly 0 (116·4/29 − 16 is not exact in floats).
  constexpr double epsilon = 216.0 / 24389.0, kappa = 24389.0 / 27.0;
  double l = y > epsilon ? 116.0 * std::cbrt(y) - 16.0 : kappa * y;
  return {l, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

double toneMapLightness(double lstar) {
  const double lm = 1.5;
  const double theta = std::log(1.4 / 0.6);
  double s = 1.0 / (1.0 + std::exp(-theta * lstar / 100.0));
  return lm * (2.0 * s - 1.0);
}

}  // namespace plume::features
