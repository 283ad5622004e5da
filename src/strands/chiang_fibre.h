#pragma once
// FibreModel::Chiang: the hair fibre of Chiang, Bitterli, Tappan & Burley 2016 ("A Practical and
// Controllable Hair and Fur Model for Production Path Tracing"), the model of Cycles' Principled
// Hair BSDF, which the references and the acquisitions render with (tools/reference). Private to
// the strands module (and its tests).
//
// Frame: T the fibre's unit tangent (root to tip), L towards the light, E towards the eye. The
// longitudinal angles are θ_i = asin(T·L) and θ_o = asin(T·E) (from the plane normal to T), φ the
// azimuth between L's and E's projections onto that plane (0: the light on the eye's side, π:
// behind the fibre), h ∈ [−1, 1] the offset across the fibre's width as the eye sees it
// (h = sin γ_o).
//
// The scattering at offset h, S(h) = Σ_p M_p(θ_i, θ_o) A_p(h, θ_o) N_p(φ, h, θ_o), is Cycles':
// its radiance form is L_o = ∫ S L_i dω_i (a white furnace, σ_a = 0, returns L_o = L_i), so a
// directional light of pelt colour c (irradiance π c) gives a fibre the radiance π c S. The lobes:
//  - p = 0 (R), 1 (TT), 2 (TRT) and the residual p = 3 (TRRT and higher, N = 1 / 2π);
//  - M_p: d'Eon et al.'s longitudinal lobe exp(−sin θ_i' sin θ_o / v) I0(cos θ_i' cos θ_o / v) /
//    (2 v sinh(1 / v)), with Chiang's roughness map v = (0.726 β + 0.812 β² + 3.7 β²⁰)², v / 4
//    for TT and 4 v for TRT and the residual, θ_i shifted by the cuticle tilt α (2°, Cycles'
//    default Offset) as Blender 3.4's Cycles shifts it: θ_i' = θ_i + 2α for R, θ_i − α for TT,
//    θ_i − 4α for TRT, so with the eye across the fibre R peaks at θ_i = −2α, TT at +α and TRT at
//    +4α (Cycles 4 and pbrt-v3 take the opposite sign of α);
//  - N_p: the trimmed logistic on [−π, π] about Φ_p = 2 p γ_t − 2 γ_o + p π, its scale
//    s = √(π/8) (0.265 β_n + 1.194 β_n² + 5.372 β_n²²) from the radial roughness β_n;
//  - A_p: Fresnel f of a dielectric (IOR η) at cos θ_o cos γ_o, the pass through the fibre
//    T = exp(−σ_a 2 cos γ_t / cos θ_t) (sin θ_t = sin θ_o / η, sin γ_t = h cos θ_o /
//    √(η² − sin² θ_o)), A_0 = f, A_1 = (1 − f)² T, A_2 = A_1 f T, A_3 = A_2 f T / (1 − f T);
//  - σ_a from a colour c by Chiang's map (Cycles' COLOR parametrization): σ_a = (ln c / (5.969 −
//    0.215 β_n + 2.532 β_n² − 10.73 β_n³ + 5.574 β_n⁴ + 0.245 β_n⁵))², per channel.
//
// Width average. pelt's renderer draws a fibre with analytic coverage: a fragment is the fibre's
// whole projected width over the pixel, shaded once. So a fragment's radiance is S averaged over
// h uniform in [−1, 1] (what Cycles' ribbons, facing the eye, sample: h = −v across the ribbon),
// S̄ = ½ ∫ S dh. The reading taken is to integrate (by quadrature, tabulated), not to sample h:
// no noise, and one evaluation per fragment and light. M_p does not depend on h, so
// S̄ = Σ_p M_p(θ_i, θ_o) N̄_p(θ_o, φ, σ_a), N̄_p = ½ ∫ A_p N_p dh, and the N̄_p are tabulated over
// |θ_o| (S̄ is even in θ_o's sign inside A_p and N_p), φ ∈ [0, π] (the h average is even in φ) and
// σ_a (nodes quadratic in σ_a up to kMaxAbsorption); the M_p over (θ_i', θ_o) on a 1° grid.
//
// As a scatterer (for multiple scattering): the fibre intercepts the light of its projected width,
// in proportion to cos θ_i, and sends into dω_o the power S̄ cos θ_o dω_o (the projected width
// seen from ω_o), so its albedo is ω(θ_i, σ_a) = ∫ S̄ cos θ_o dω_o / cos θ_i and its asymmetry
// g = ∫ S̄ cos θ_o (−L·E) dω_o / ∫ S̄ cos θ_o dω_o (the mean cosine of the scattering angle); both
// tabulated over θ_i and σ_a.

#include <pelt/core/math.h>

#include <cstdint>
#include <vector>

namespace pelt {

class ChiangFibre {
 public:
  // β_m (Roughness), β_n (Radial Roughness), the IOR and the cuticle tilt α in radians.
  ChiangFibre(float roughness, float radial_roughness, float ior = 1.55f, float alpha = radians(2.0f));

  // A shared, lazily built fibre for these parameters (the tables take a fraction of a second;
  // thread-safe; lives until the process ends).
  static const ChiangFibre& shared(float roughness, float radial_roughness, float ior = 1.55f);

  // Chiang's colour → absorption map (per channel, c clamped to [1e-4, 1]).
  static float absorption_from_color(float c, float radial_roughness);

  // Where an absorption lies among the tables' nodes: node k and the weight of node k + 1.
  struct AbsorptionIndex {
    int k = 0;
    float w = 0.0f;
  };
  static AbsorptionIndex absorption_index(float sigma_a);

  // S at offset h for one channel of absorption σ_a, evaluated directly (no tables; for tests).
  float at_offset(const Vec3& T, const Vec3& L, const Vec3& E, float h, float sigma_a) const;
  // One lobe p (0..3) of S at offset h, directly.
  float lobe_at_offset(int p, const Vec3& T, const Vec3& L, const Vec3& E, float h, float sigma_a) const;
  // S̄, the width average, from the tables, for the three channels of a strand.
  Vec3 width_averaged(const Vec3& T, const Vec3& L, const Vec3& E, const AbsorptionIndex idx[3]) const;
  // S̄ for one channel (tests and the tables of albedo and asymmetry).
  float width_averaged(const Vec3& T, const Vec3& L, const Vec3& E, float sigma_a) const;
  // One lobe p of S̄ (tables).
  float lobe_averaged(int p, const Vec3& T, const Vec3& L, const Vec3& E, float sigma_a) const;

  // The fibre as a scatterer for a light at |sin θ_i| = abs_sin_ti (see above), tabulated. The
  // albedo is the power out over that of the fibre without absorption at the same θ_i (1 there),
  // so that the model's excess at grazing light (power_ratio) does not count as light.
  float albedo(float abs_sin_ti, const AbsorptionIndex& idx) const;
  // ∫ S̄ cos θ_o dω_o / cos θ_i without absorption (by quadrature; 1 for a fibre that conserves
  // energy).
  float power_ratio(float abs_sin_ti) const;
  float asymmetry(float abs_sin_ti, const AbsorptionIndex& idx) const;

  float variance() const { return v_; }  // v of the R lobe
  float logistic_scale() const { return s_; }

  static constexpr float kMaxAbsorption = 4.0f;
  static constexpr int kAbsorptionNodes = 24;

 private:
  struct Angles {
    float sin_i, cos_i, sin_o, cos_o, phi;
  };
  static Angles angles(const Vec3& T, const Vec3& L, const Vec3& E);
  float longitudinal(int p, float sin_i, float cos_i, float sin_o, float cos_o) const;  // direct
  float longitudinal_table(int p, float theta_i, float theta_o) const;
  float azimuthal(int p, float phi, float h, float sin_o, float cos_o, float sigma_a) const;  // A_p N_p
  float azimuthal_table(int p, float abs_theta_o, float phi, const AbsorptionIndex& idx) const;
  float averaged_from_angles(const Angles& a, const AbsorptionIndex& idx, int only_lobe) const;
  void build_longitudinal();
  void build_azimuthal();
  void build_moments();

  float ior_, alpha_, v_, s_;
  std::vector<float> mp_;  // [p][i][o] over θ in [−π/2, π/2]
  std::vector<float> np_;  // [p][k][t][j]: p 0..3 (p = 0 and 3 use k = 0 of their own), |θ_o|, φ
  static float lookup(const std::vector<float>& table, float abs_sin_ti, const AbsorptionIndex& idx);
  std::vector<float> alb_;  // [k][t] over |θ_i|
  std::vector<float> asym_;
};

}  // namespace pelt
