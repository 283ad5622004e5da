// The Chiang et al. 2016 fibre (src/strands/chiang_fibre.h): energy, reciprocity, the forward
// TT lobe, the lobes' longitudinal shifts, and the tables against direct evaluation.
#include "chiang_fibre.h"

#include <pelt/strands/strands.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {

namespace {

const Vec3 kT(0, 0, 1);  // the fibre along z

Vec3 direction(float theta_deg, float phi_deg) {  // θ from the plane normal to T, φ about T from x
  const float t = radians(theta_deg), p = radians(phi_deg);
  return {std::cos(t) * std::cos(p), std::cos(t) * std::sin(p), std::sin(t)};
}

// S averaged over h ∈ [−1, 1] by direct evaluation (h = sin γ, midpoint in γ).
double width_average_direct(const ChiangFibre& f, const Vec3& L, const Vec3& E, float sigma) {
  constexpr int n = 200;
  double s = 0.0;
  for (int q = 0; q < n; ++q) {
    const double g = -0.5 * double(kPi) + double(kPi) * (q + 0.5) / n;
    s += std::cos(g) * double(f.at_offset(kT, L, E, float(std::sin(g)), sigma));
  }
  return 0.5 * s * double(kPi) / n;
}

// ∫ g(ω) dω over the sphere (θ from -90° to 90° against the plane across the fibre, φ around it),
// 180 x 180 midpoint nodes.
template <class G>
double over_sphere(G&& g) {
  constexpr int nt = 180, np = 180;
  double sum = 0.0;
  for (int i = 0; i < nt; ++i) {
    const float t = -90.0f + 180.0f * (float(i) + 0.5f) / float(nt);
    for (int j = 0; j < np; ++j) {
      const float p = 360.0f * (float(j) + 0.5f) / float(np);
      sum += double(g(direction(t, p))) * std::cos(double(radians(t)));
    }
  }
  return sum * double(kPi / nt) * double(2.0f * kPi / np);
}

}  // namespace

// White furnace (σ_a = 0). Under uniform light a fibre returns it, ∫ S dω_i = 1 at every offset
// h (Cycles' and pbrt's form, the furnace pbrt tests); by M_p's symmetry the width average
// integrated over the sphere of outgoing directions, ∫ S̄ dω_o, is ≈ 1 too. The power balance
// ∫ S̄ cos θ_o dω_o = cos θ_i (what a lit fibre sends out against what it intercepts) holds near
// normal incidence and not at grazing light, where d'Eon's M_p (normalised over θ_i) spreads more
// than cos θ_i (fur: 0.99 across the fibre, 1.07 at θ_i = 60°, 1.57 at 80°): albedo() is taken
// relative to it (1 without absorption). Measured: ∫ S dω_i = 0.999 with the eye across the
// fibre, 1.02–1.03 at θ_o = 40°, 0.94–1.07 at 75° (the tilt shifts M_p off its normalisation);
// ∫ S̄ dω_o = 0.94–1.05 up to θ_i = 60°, 0.80–0.84 at 80°.
TEST(ChiangFibre, WhiteFurnaceConservesEnergy) {
  for (float beta : {0.3f, 0.45f, 0.6f}) {
    const ChiangFibre f(beta, beta);
    for (float to : {0.0f, 40.0f, 75.0f}) {
      for (float h : {0.0f, 0.5f, 0.9f}) {
        const Vec3 E = direction(to, 0.0f);
        const double in = over_sphere([&](const Vec3& L) { return f.at_offset(kT, L, E, h, 0.0f); });
        EXPECT_NEAR(in, 1.0, to < 60.0f ? 0.035 : 0.07) << "β " << beta << ", θ_o " << to << ", h " << h;
      }
    }
    for (float ti : {0.0f, 30.0f, 60.0f, 80.0f}) {
      const Vec3 L = direction(ti, 0.0f);
      const double out = over_sphere([&](const Vec3& E) { return f.width_averaged(kT, L, E, 0.0f); });
      EXPECT_LE(out, 1.05) << "β " << beta << ", θ_i " << ti;
      EXPECT_GE(out, ti < 70.0f ? 0.93 : 0.75) << "β " << beta << ", θ_i " << ti;
      if (ti <= 30.0f) {
        EXPECT_NEAR(f.power_ratio(std::sin(radians(ti))), 1.0, 0.07) << "β " << beta << ", θ_i " << ti;
      }
      EXPECT_EQ(f.albedo(std::sin(radians(ti)), ChiangFibre::absorption_index(0.0f)), 1.0f);
    }
  }
}

TEST(ChiangFibre, AbsorptionTakesLightAwayAndColourMapsToAbsorption) {
  EXPECT_EQ(ChiangFibre::absorption_from_color(1.0f, 0.3f), 0.0f);
  // Chiang's map at β_n = 0.3: (ln 0.5 / 5.8876)², the fur's red.
  EXPECT_NEAR(ChiangFibre::absorption_from_color(0.5f, 0.3f), 0.013861f, 2e-5f);
  EXPECT_GT(ChiangFibre::absorption_from_color(0.2f, 0.3f), ChiangFibre::absorption_from_color(0.5f, 0.3f));
  const ChiangFibre f(0.3f, 0.3f);
  float last = 2.0f;
  for (float sigma : {0.0f, 0.05f, 0.2f, 1.0f, 4.0f}) {
    const float a = f.albedo(0.3f, ChiangFibre::absorption_index(sigma));
    EXPECT_LT(a, last) << sigma;
    last = a;
  }
  // A black fibre keeps R (about 5 % at IOR 1.55 averaged over the width) and little else.
  EXPECT_LT(last, 0.12f);
  EXPECT_GT(last, 0.03f);
}

// The tables (width average over h, the lobes' M_p on a 1° grid) against direct quadrature.
TEST(ChiangFibre, TablesMatchDirectEvaluation) {
  const ChiangFibre f(0.3f, 0.3f);
  for (float sigma : {0.0f, 0.03f, 0.4f}) {
    for (const auto& [ti, pi, to, po] : std::vector<std::array<float, 4>>{{0, 0, 0, 180},
                                                                          {10, 0, -15, 170},
                                                                          {30, 0, -30, 0},
                                                                          {45, 0, 20, 90},
                                                                          {-60, 0, 50, 140},
                                                                          {5, 0, 0, 30},
                                                                          {70, 0, -65, 180}}) {
      const Vec3 L = direction(ti, pi), E = direction(to, po);
      const double direct = width_average_direct(f, L, E, sigma);
      const double table = f.width_averaged(kT, L, E, sigma);
      EXPECT_NEAR(table, direct, 0.03 * direct + 1e-4) << sigma << ": " << ti << " " << to << " " << po;
    }
  }
}

// Light and eye exchanged: on the specular cone (θ_i = −θ_o) without the cuticle tilt the width
// average is symmetric (M_p is, and N̄_p depends on |θ_o| = |θ_i| there); off it, and with the
// tilt, the model is not reciprocal (Chiang et al.'s h-sampled N_p; the tilt shifts θ_i only).
TEST(ChiangFibre, ReciprocalOnTheSpecularConeWithoutTilt) {
  const ChiangFibre f(0.3f, 0.3f, 1.55f, 0.0f);
  for (float t : {0.0f, 15.0f, 40.0f, 70.0f}) {
    for (float phi : {0.0f, 35.0f, 90.0f, 150.0f, 180.0f}) {
      const Vec3 L = direction(t, 0.0f), E = direction(-t, phi);
      const float a = f.width_averaged(kT, L, E, 0.05f), b = f.width_averaged(kT, E, L, 0.05f);
      EXPECT_NEAR(a, b, 1e-4f * a + 1e-7f) << t << ", " << phi;
      const double da = width_average_direct(f, L, E, 0.05f), db = width_average_direct(f, E, L, 0.05f);
      EXPECT_NEAR(da, db, 1e-3 * da + 1e-7) << t << ", " << phi;
    }
  }
}

// A fibre that hardly absorbs sends most light on through itself (TT), forwards.
TEST(ChiangFibre, TransmissionDominatesForwardsForLowAbsorption) {
  const ChiangFibre f(0.3f, 0.3f);
  const float sigma = ChiangFibre::absorption_from_color(0.5f, 0.3f);
  const Vec3 L = direction(0.0f, 0.0f);
  const Vec3 forward = direction(0.0f, 180.0f), back = direction(0.0f, 0.0f);
  const float tt = f.lobe_averaged(1, kT, L, forward, sigma);
  float others = 0.0f;
  for (int p : {0, 2, 3}) others += f.lobe_averaged(p, kT, L, forward, sigma);
  EXPECT_GT(tt, 3.0f * others);
  EXPECT_GT(f.width_averaged(kT, L, forward, sigma), 3.0f * f.width_averaged(kT, L, back, sigma));
  // As a scatterer: mostly forwards, g > 0; a black fibre (R alone, which glances forwards off
  // the fibre's edges) much less so.
  const ChiangFibre::AbsorptionIndex idx = ChiangFibre::absorption_index(sigma);
  EXPECT_GT(f.asymmetry(0.7f, idx), 0.0f);
  EXPECT_GT(f.asymmetry(0.0f, idx), 0.25f);
  EXPECT_LT(f.asymmetry(0.0f, ChiangFibre::absorption_index(ChiangFibre::kMaxAbsorption)),
            0.5f * f.asymmetry(0.0f, idx));
  EXPECT_GT(f.albedo(0.0f, idx), 0.85f);
}

// The cuticle tilt α shifts the lobes' longitudinal peaks: with the eye across the fibre, R peaks
// at θ_i = −2α, TT at +α and TRT at +4α (Blender 3.4's Cycles; chiang_fibre.h).
TEST(ChiangFibre, LobesAreShiftedLongitudinallyByTheCuticleTilt) {
  const float alpha = radians(2.0f);
  const ChiangFibre f(0.3f, 0.3f, 1.55f, alpha);
  const auto peak = [&](int p, float phi_deg, float h) {
    float best = -1.0f, at = 0.0f;
    for (int i = -300; i <= 300; ++i) {
      const float ti = 0.1f * float(i);
      const float v = f.lobe_at_offset(p, kT, direction(ti, 0.0f), direction(0.0f, phi_deg), h, 0.0f);
      if (v > best) best = v, at = ti;
    }
    return at;
  };
  EXPECT_NEAR(peak(0, 0.0f, 0.0f), -2.0f * 2.0f, 0.15f);  // R, back towards the light at h = 0
  EXPECT_NEAR(peak(1, 180.0f, 0.0f), 2.0f, 0.15f);        // TT, straight through at h = 0
  EXPECT_NEAR(peak(2, 0.0f, 0.0f), 4.0f * 2.0f, 0.3f);    // TRT, back at h = 0
  // The untilted fibre peaks on the specular cone.
  const ChiangFibre g(0.3f, 0.3f, 1.55f, 0.0f);
  EXPECT_NEAR(std::abs(g.lobe_at_offset(1, kT, direction(3, 0), direction(0, 180), 0, 0) -
                       g.lobe_at_offset(1, kT, direction(-3, 0), direction(0, 180), 0, 0)),
              0.0f, 1e-4f);
}

TEST(ChiangFibre, ParsesAndNamesTheModel) {
  EXPECT_EQ(parse_fibre_model("chiang"), FibreModel::Chiang);
  EXPECT_STREQ(fibre_model_name(FibreModel::Chiang), "chiang");
}

}  // namespace pelt
