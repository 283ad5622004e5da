// The BTF's response to environment light (btf/env_response.h).
#include <pelt/btf/env_response.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {
namespace {

LowPassBtf constant_btf(std::vector<HemiDirection> dirs, int k, const Vec3& c) {
  LowPassBtf b(dirs, dirs, k);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i)
      for (int v = 0; v < b.view_count(); ++v)
        for (int l = 0; l < b.light_count(); ++l) b.set_sample(i, j, v, l, c);
  return b;
}

}  // namespace

// Σ Ω_l = 2π (1 − cos θmax / 2): the hemisphere less what the horizon fade takes.
TEST(EnvResponse, ConstantBtfRespondsWithItsValueTimesTheLitSolidAngle) {
  const Vec3 c(0.2f, 0.5f, 0.9f);
  const LowPassBtf b = constant_btf(ubo2003_directions(), 2, c);
  const BtfEnvResponse r(b);
  const float expect = 2 * kPi * (1 - std::cos(radians(75.0f)) / 2);
  EXPECT_NEAR(r.total_solid_angle(), expect, 1e-3f * expect);
  for (int v = 0; v < b.view_count(); v += 7) {
    Vec3 a, d;
    r.eval(b.texel_weights(Vec2(0.3f, 0.8f)), b.view_weights(b.views()[size_t(v)].vector()), a, d);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a[ch], c[ch] * expect, 2e-3f * expect) << "view " << v;
    // Light from every direction alike: the mean light direction is the normal.
    const Vec3 n = glm::normalize(d);
    EXPECT_GT(n.z, 0.999f) << "view " << v;
  }
}

TEST(EnvResponse, SamplingUpToTheHorizonCoversTheHemisphere) {
  // Rings up to 89° (the fade's latest start): 2π (1 − cos 89° / 2).
  std::vector<HemiDirection> dirs = {{0, 0}};
  for (float t : {30.0f, 60.0f, 89.0f})
    for (int a = 0; a < 12; ++a) dirs.push_back({t, 30.0f * float(a)});
  const LowPassBtf b = constant_btf(dirs, 1, Vec3(1));
  const LightFootprints f = light_footprints(b);
  double sum = 0;
  for (float o : f.solid_angle) {
    EXPECT_GE(o, 0.0f);
    sum += o;
  }
  EXPECT_NEAR(sum, 2 * kPi * (1 - std::cos(radians(89.0f)) / 2), 2e-3);
  // A sample's footprint is centred near it: its mean direction points its way.
  for (size_t l = 0; l < dirs.size(); ++l) {
    const Vec3 m = glm::normalize(f.moment[l]);
    EXPECT_LT(degrees(angle_between(m, dirs[l].vector())), 12.0f) << "light " << l;
  }
}

TEST(EnvResponse, OneLitSampleGivesItsFootprintAndDirection) {
  // Only the light sample at (45°, 0°) reflects: A is its footprint's solid angle times the
  // value, D points toward it.
  LowPassBtf b(ubo2003_directions(), ubo2003_directions(), 1);
  int lit = -1;
  for (int l = 0; l < b.light_count(); ++l)
    if (b.lights()[size_t(l)].theta_deg == 45 && b.lights()[size_t(l)].phi_deg == 0) lit = l;
  ASSERT_GE(lit, 0);
  for (int v = 0; v < b.view_count(); ++v) b.set_sample(0, 0, v, lit, Vec3(2.0f));
  const LightFootprints f = light_footprints(b);
  const BtfEnvResponse r(b);
  Vec3 a, d;
  r.eval(b.texel_weights(Vec2(0)), b.view_weights(Vec3(0, 0, 1)), a, d);
  EXPECT_NEAR(a.x, 2.0f * f.solid_angle[size_t(lit)], 1e-5f);
  EXPECT_LT(degrees(angle_between(glm::normalize(d), direction_from_angles(45, 0))), 3.0f);
}

}  // namespace pelt
