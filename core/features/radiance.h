#pragma once
/// Radiometric building blocks of the intensity feature (paper §4.2–4.3, eq. 10): the two-lobe
/// Henyey–Greenstein phase function, Planck emission, Cycles' blackbody emission, and the
/// CIE L*a*b* conversion of the linear intensity (paper §5.2.1).
#include <glm/glm.hpp>

#include "scene/scene.h"

namespace plume::features {

/// Two-lobe phase function (1 − b)·HG(g1, μ) + b·HG(g2, μ), each lobe normalised to integrate
/// to 1 over the sphere (HG(g, μ) = (1 − g²) / (4π (1 + g² − 2gμ)^{3/2})). μ is the cosine
/// between the light's propagation direction and the direction toward the eye (μ = 1: forward).
/// The released code uses 0.5·(1 − g²)/(1 + g² − 2gμ)^{3/2}, i.e. 2π × this; Plume uses the
/// normalised form so that single scattering is in physical units (docs/deviations.md).
double phaseTwoLobe(const scene::Medium& medium, double cosTheta);

/// Planck's law per wavelength (paper §4.3): B(λ, C) = 2hc²/λ⁵ / (exp(hc/(λ k C)) − 1), in
/// W·sr⁻¹·m⁻³, for λ in metres and C in Kelvin; 0 for C ≤ 0. Temperatures are clamped to
/// 1e6 K so that the result stays finite in float.
double planckRadiance(double lambdaMetres, double kelvin);

/// Wavelengths of the Planck mode's R, G, B channels: 602, 536 and 448 nm (spec §5.1).
inline constexpr double kPlanckLambda[3] = {602e-9, 536e-9, 448e-9};

/// Cycles' blackbody colour (Rec.709 linear, luminance ≈ 1) of a temperature in Kelvin: the
/// rational/cubic fit of Cycles' `svm_math_blackbody_color_rec709` (Blender ≥ 3.2, tables in
/// intern/cycles/kernel/tables.h), constant below 800 K and above 12000 K. Negative components
/// (gamut wider than Rec.709) are clamped to 0, as Cycles' Blackbody node does.
glm::dvec3 cyclesBlackbodyColor(double kelvin);

/// Emission coefficient (radiance per unit length) of Cycles' Principled Volume blackbody
/// term (svm_node_principled_volume, intern/cycles/kernel/svm/closure.h):
///   ε = blackbody_tint · σ_SB·10⁻⁶/π · mix(1, C⁴, intensity) · colour(C),  σ_SB = 5.670373e-8,
/// and 0 when the weight σ_SB·10⁻⁶/π·mix(1, C⁴, intensity) is ≤ 1e-5 (CLOSURE_WEIGHT_CUTOFF).
/// Not scaled by density (only by the object's volume density, 1 for a fluid domain mesh).
/// Temperatures are clamped to [0, 1e6] K. There is no tint (Blender's default, white, in every
/// scene Plume imports).
///
/// The Cycles-compatible mode (Medium::Emission::CyclesBlackbody; Blender data imports) uses it
/// with Blender's semantics end to end:
///   - C = material Temperature (K) × the `temperature` attribute, which Blender derives from
///     Mantaflow's flame grid (rna_FluidModifier_temperature_grid_get): flame > 0.01 ?
///     flame_ignition + flame·(flame_max_temp − flame_ignition) : 0. Plume stores that product
///     per node (PreparedVolume::blackbodyTemperature; offset, scale and threshold from the
///     scene) and, as Cycles, interpolates C trilinearly and evaluates ε at the sample point.
///   - The emission is absorbed by the full extinction σ_t = density × Density (Cycles'
///     (color + absorption)·density, = σ_t for a black absorption colour) and integrated as
///     ε·(1 − e^{−σΔ})/σ per step (Cycles' volume_emission_integrate).
///   - The emission scattered once by the medium is added (features::scatteredEmission in
///     volume_fields.h): Cycles includes it even with volume bounces 0.
///   - Difference: Cycles' Principled Volume does not clamp negative fit components (blue below
///     ≈1900 K is slightly negative); Plume clamps, so intensity stays ≥ 0 (on small_fire the
///     relative RMSE against Cycles changes by < 1e-4).
/// tests/core/features/test_cycles_comparison.cpp measures the mode against Cycles renders.
glm::dvec3 cyclesBlackbodyEmission(double kelvin, double intensity);

/// CIE L*a*b* (D65 white) of a linear Rec.709 RGB radiance, treated as linear (the released
/// code decodes it as sRGB first; Plume follows the paper: the radiance is already linear).
/// L* may exceed 100 for radiance above 1.
glm::dvec3 linearRgbToLab(const glm::dvec3& rgb);

/// Tone-mapped lightness of the learning stage: L_M·(2·sigmoid(θ_T·L*/100) − 1) with
/// L_M = 1.5 and θ_T = ln(1.4/0.6) (spec learning §standardization), in [0, 1.5).
double toneMapLightness(double lstar);

}  // namespace plume::features
