#pragma once
/// Pigment mixing for the transparent style (paper §9, Fig. 10; spec strokes.md §15).
///
/// Kubelka–Munk two-constant theory: each of four pigments has a per-wavelength absorption K(λ)
/// and scattering S(λ) (36 samples, 380–730 nm every 10 nm). A mixture with concentrations c has
/// K = Σ c_i K_i, S = Σ c_i S_i; an opaque layer reflects R∞ = 1 + K/S − sqrt((K/S)² + 2K/S);
/// the Saunderson correction R = k1 + (1 − k1)(1 − k2) R∞ / (1 − k2 R∞) accounts for the surface.
/// R(λ) is integrated against the CIE 1931 2° colour matching functions under D65 into XYZ and
/// turned into linear sRGB (white-balanced so that R ≡ 1 gives (1,1,1)).
///
/// The latent space (the idea of Sochorová & Jamriška 2021, with our own pigments, tables and
/// solver): z = (c, r) with c four concentrations (≥ 0, Σ = 1) and r an RGB residual.
/// encode(x) = (c*(x), x − KM(c*(x))) where c*(x) approximately solves KM(c) = x (a 33³ table over
/// sRGB-encoded RGB, solved once by projected Gauss–Newton, looked up trilinearly);
/// decode(c, r) = KM(c) + r. Hence decode(encode(x)) = x exactly up to float error, and mixing
/// is linear interpolation of latents: blue and yellow mix to green as paint does.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace plume::paint {

inline constexpr int kPigmentCount = 4;
inline constexpr int kWavelengthCount = 36;  ///< 380, 390, …, 730 nm
inline constexpr float kWavelengthMin = 380.0f;
inline constexpr float kWavelengthStep = 10.0f;

/// A point of the latent space: concentrations (≥ 0, summing to 1 for encoded colours) and the
/// linear-RGB residual. Linear combinations of latents with weights summing to 1 are latents.
struct PigmentLatent {
  float c[4];
  float residual[3];
};

/// (1 − t)·a + t·b, component-wise.
PigmentLatent lerp(const PigmentLatent& a, const PigmentLatent& b, float t);

/// One pigment's Kubelka–Munk constants (per unit concentration, arbitrary but common units).
struct Pigment {
  std::string name;
  std::array<float, kWavelengthCount> absorption;  ///< K(λ) ≥ 0
  std::array<float, kWavelengthCount> scattering;  ///< S(λ) > 0
};

/// Reflectance of an opaque layer, R∞ = 1 + K/S − sqrt((K/S)² + 2K/S), evaluated in the
/// cancellation-free form 1 / (1 + q + sqrt(q² + 2q)), q = K/S ≥ 0. In (0, 1].
float kmReflectance(float absorption, float scattering);

/// Saunderson surface correction of an internal reflectance rInf ∈ [0, 1]: k1 the external
/// (specular) and k2 the internal surface reflection.
float saundersonCorrection(float rInf, float k1, float k2);

class PigmentModel {
 public:
  /// Saunderson coefficients of the standard model.
  static constexpr float kSaundersonK1 = 0.02f;
  static constexpr float kSaundersonK2 = 0.6f;
  /// Cells per axis of the encode table (over sRGB-encoded RGB in [0,1]³).
  static constexpr int kTableSize = 33;

  /// Name of the embedded resource (resources/embed/) holding the standard model's encode table,
  /// as written by encodedTable(); regenerate it with `bench_pigment write-table <file>`.
  static constexpr const char* kStandardTableResource = "pigment_table_33.u16";

  /// The model with the four standard primaries (titanium-like white, phthalo-like cyan-blue,
  /// quinacridone-like magenta, hansa-like yellow; docs/pigments.md). Built once, thread-safe; the
  /// encode table comes from the embedded resource kStandardTableResource (a fresh solve of the
  /// same table, tests/core/pigment checks that), solved at first use only if that is missing.
  static const PigmentModel& standard();

  /// Builds a model from four pigments and solves its encode table (≈ 0.5 s on 2 cores).
  explicit PigmentModel(std::array<Pigment, kPigmentCount> pigments);
  /// Builds a model from four pigments with the encode table `table` (the bytes encodedTable()
  /// writes). Throws InputError when its size is not that of a kTableSize³ table.
  PigmentModel(std::array<Pigment, kPigmentCount> pigments, std::string_view table);

  /// The encode table as bytes: kTableSize³ nodes in index order, each four concentrations as
  /// little-endian uint16 (c·65535 rounded; quantisation ≤ 7.7e-6, absorbed by the residual of
  /// encode, so decode(encode(x)) = x still holds exactly).
  std::string encodedTable() const;

  /// Latent of a linear-RGB colour. Any finite input is accepted (the table lookup clamps to
  /// [0,1]³, the residual carries the rest); non-finite components are treated as 0.
  PigmentLatent encode(glm::vec3 linearRgb) const;
  /// Linear RGB of a latent: KM(c) + residual. Negative concentrations count as 0; c need not
  /// sum to 1 (KM depends only on the ratios); all-zero c gives the perfect reflector (1,1,1).
  glm::vec3 decode(const PigmentLatent& latent) const;
  /// decode((1 − t)·encode(a) + t·encode(b)), linear RGB in and out.
  glm::vec3 mix(glm::vec3 a, glm::vec3 b, float t) const;

  /// KM(c): linear RGB of the pigment mixture alone (no residual). When `jacobian` is given,
  /// also writes ∂rgb/∂c_i to jacobian[i] (for gradient-based fitting).
  glm::vec3 mixtureRgb(const float c[4], glm::vec3* jacobian = nullptr) const;

  /// The per-wavelength reflectance (Saunderson-corrected) of the mixture c.
  std::array<float, kWavelengthCount> mixtureReflectance(const float c[4]) const;

  /// GLSL 4.5 source defining `vec3 pigmentDecode(vec4 c, vec3 residual)` (and
  /// `float pigmentKmReflectance(float k, float s)`), the tables baked in as constants; it
  /// computes what decode() computes (the same per-wavelength terms; sums in another order).
  std::string glslDecode() const;

  const std::array<Pigment, kPigmentCount>& pigments() const { return pigments_; }
  /// Linear-RGB weights of each wavelength's reflectance (rows r, g, b), white-balanced.
  const std::array<glm::vec3, kWavelengthCount>& spectralToRgb() const { return toRgb_; }
  /// The concentrations stored at table node (i, j, k) (sRGB-encoded r, g, b = i/32, j/32, k/32).
  std::array<float, 4> tableEntry(int i, int j, int k) const;

 private:
  void setUpSpectra();
  void solveTable();
  std::array<float, 4> solveConcentrations(glm::vec3 linearRgb, std::array<float, 4> start) const;

  std::array<Pigment, kPigmentCount> pigments_;
  std::array<glm::vec3, kWavelengthCount> toRgb_{};
  static_assert(kWavelengthCount % 4 == 0, "mixtureRgb works on four wavelengths at a time");
  // The same constants laid out per pigment / channel for mixtureRgb's four-wide loop.
  alignas(16) float absorption_[kPigmentCount][kWavelengthCount]{};
  alignas(16) float scattering_[kPigmentCount][kWavelengthCount]{};
  alignas(16) float toRgbLanes_[3][kWavelengthCount]{};
  std::vector<std::array<float, 4>> table_;  ///< kTableSize³, index (k·n + j)·n + i
};

/// The standard model's pigments (K, S tabulated from the closed forms in pigment.cpp).
std::array<Pigment, kPigmentCount> standardPigments();

}  // namespace plume::paint
