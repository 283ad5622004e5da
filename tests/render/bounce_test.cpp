#include <pelt/btf/pbtf.h>
#include <pelt/geometry/mesh.h>
#include <pelt/render/bounce.h>
#include <pelt/render/btf_shader.h>
#include <pelt/render/curved_horizon.h>

#include <gtest/gtest.h>

#include <cmath>

#include "../testing.h"
#include "directional_light.h"

namespace pelt {
namespace {

using testing::directional;

// An n x n grid of squares, side `a`, in the plane z = `z`, facing +z (up) or -z.
void add_plate(int n, float a, float z, bool up, std::vector<Vec3>& pos, std::vector<Vec3>& nrm,
               std::vector<glm::uvec3>& tris) {
  const uint32_t base = uint32_t(pos.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      pos.push_back(Vec3(a * (float(i) / float(n) - 0.5f), a * (float(j) / float(n) - 0.5f), z));
      nrm.push_back(Vec3(0, 0, up ? 1.0f : -1.0f));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t v = base + uint32_t(j * (n + 1) + i);
      const glm::uvec3 t1(v, v + 1, v + uint32_t(n) + 2), t2(v, v + uint32_t(n) + 2, v + uint32_t(n) + 1);
      tris.push_back(up ? t1 : glm::uvec3(t1.x, t1.z, t1.y));
      tris.push_back(up ? t2 : glm::uvec3(t2.x, t2.z, t2.y));
    }
}

// The view factor from a point to a parallel rectangle X·d by Y·d whose corner lies on the
// point's normal at distance d (the textbook closed form).
double corner_view_factor(double X, double Y) {
  const double a = std::sqrt(1 + X * X), b = std::sqrt(1 + Y * Y);
  return (X / a * std::atan(Y / a) + Y / b * std::atan(X / b)) / (2 * std::acos(-1.0));
}

}  // namespace

// Two parallel unit squares 0.5 apart, facing each other; the lower one lit straight on by a
// light of colour 1 (no shadow map: it reaches the lower plate through the upper one). The upper
// plate's centre gathers the lower plate's radiance ρ times the view factor to it.
TEST(Bounce, FacingPlatesGatherTheViewFactor) {
  std::vector<Vec3> pos, nrm;
  std::vector<glm::uvec3> tris;
  add_plate(40, 1.0f, 0.0f, true, pos, nrm, tris);
  const size_t upper = pos.size();
  add_plate(40, 1.0f, 0.5f, false, pos, nrm, tris);
  const size_t centre = upper + 20 * 41 + 20;
  ASSERT_NEAR(pos[centre].x, 0.0f, 1e-6f);
  const float albedo = 0.5f;
  const double expected = albedo * 4 * corner_view_factor(1.0, 1.0);  // 0.277
  for (int emitters : {100000, 800}) {  // every vertex, and an even eighth or so of them
    const auto b =
        bounce_radiance(pos, nrm, tris, {directional(Vec3(0, 0, 1))}, nullptr, Vec3(albedo), emitters);
    ASSERT_EQ(b.size(), pos.size());
    EXPECT_NEAR(b[centre].x, expected, 0.03 * expected) << emitters << " emitters";
    EXPECT_FLOAT_EQ(b[centre].x, b[centre].z);
    // The lit plate faces the unlit one, which sends nothing back (one bounce).
    EXPECT_EQ(b[20 * 41 + 20].x, 0.0f);
  }
  // No light, no bounce; the environment alone lights both plates, so each gathers the other.
  const auto dark = bounce_radiance(pos, nrm, tris, {}, nullptr, Vec3(albedo), 100000);
  EXPECT_EQ(dark[centre], Vec3(0));
  LightDesc entry;
  entry.type = LightType::Environment;
  entry.color = Vec3(0.2f);
  const Environment env({entry}, {nullptr}, Vec3(0, 1, 0));
  const auto lit = bounce_radiance(pos, nrm, tris, {}, &env, Vec3(albedo), 100000);
  EXPECT_GT(lit[centre].x, 0.0f);
  EXPECT_GT(lit[20 * 41 + 20].x, 0.0f);
}

// On a convex body no two points face each other: nothing bounces.
TEST(Bounce, ConvexSphereGathersNothing) {
  const Mesh m = load_mesh(testing::data_dir() / "meshes/sphere.obj");
  const auto b = bounce_radiance(m.positions, m.normals, m.triangles, {directional(Vec3(1, 0.5f, 0.2f))},
                                 nullptr, Vec3(0.8f), 4096);
  float most = 0;
  for (const Vec3& v : b) most = std::max(most, std::max(v.x, std::max(v.y, v.z)));
  EXPECT_LT(most, 1e-3f);
}

// κ of a sphere is one over its radius; a plane's is 0.
TEST(CurvedHorizon, CurvatureOfASphereAndAPlane) {
  const Mesh m = load_mesh(testing::data_dir() / "meshes/sphere.obj");
  const float r = glm::length(m.positions[0] - m.bounds().center());
  const auto k = convex_curvature(m.positions, m.normals, m.triangles);
  for (size_t i = 0; i < k.size(); i += 17) EXPECT_NEAR(k[i], 1.0f / r, 0.03f / r) << "vertex " << i;
  std::vector<Vec3> pos, nrm;
  std::vector<glm::uvec3> tris;
  add_plate(8, 1.0f, 0.0f, true, pos, nrm, tris);
  for (float v : convex_curvature(pos, nrm, tris)) EXPECT_EQ(v, 0.0f);
  // Δ = acos(R / (R + h)): strands of a tenth of the radius see 24.6° past the horizon.
  EXPECT_NEAR(horizon_lift(1.0f / r, 0.1f * r), std::acos(1.0f / 1.1f), 1e-5f);
  EXPECT_EQ(horizon_lift(0.0f, 1.0f), 0.0f);
  EXPECT_EQ(horizon_lift(1e6f, 1.0f), kMaxHorizonLift);
}

// The remap: unchanged while the light is high, the curved horizon 90° + Δ onto 90°, continuous
// and monotone in θ, the azimuth kept, unit length.
TEST(CurvedHorizon, RemapKeepsHighLightsAndMovesTheHorizon) {
  const float lift = radians(20.0f);
  auto at = [](float theta_deg, float phi_deg) {
    const float t = radians(theta_deg), p = radians(phi_deg);
    return Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
  };
  auto theta_of = [](const Vec3& l) { return std::acos(std::clamp(l.z, -1.0f, 1.0f)) * 180.0f / kPi; };
  EXPECT_EQ(lift_horizon(at(45, 30), lift), at(45, 30));
  EXPECT_EQ(lift_horizon(at(70, 30), 0.0f), at(70, 30));
  EXPECT_NEAR(theta_of(lift_horizon(at(110, 30), lift)), 90.0f, 1e-3f);
  EXPECT_NEAR(theta_of(lift_horizon(at(130, 30), lift)), 110.0f, 1e-3f);
  float prev = 0;
  for (float t = 0; t <= 180.0f; t += 0.5f) {
    const Vec3 l = lift_horizon(at(t, 30), lift);
    EXPECT_NEAR(glm::length(l), 1.0f, 1e-4f);
    const float tp = theta_of(l);
    EXPECT_GE(tp, prev - 1e-3f) << t;
    EXPECT_LE(tp - prev, 0.5f + 1e-3f) << t;  // no jump
    if (t > 0 && t < 180) {
      EXPECT_NEAR(std::atan2(l.y, l.x), radians(30.0f), 1e-4f) << t;
    }
    prev = tp;
  }
}

// The acquired fur BTF sends nothing under a light at the flat horizon; with the fur's horizon
// lifted (a curved body) the same light lights it, and the bounce adds A · b / π.
TEST(CurvedHorizon, BtfShaderLightsTheTerminatorOfCurvedFur) {
  const LowPassBtf btf = read_pbtf(testing::data_dir() / "btf/fur_acquired.pbtf");
  const BtfEnvResponse response(btf);
  const BtfShader shader(btf, {directional(Vec3(1, 0, 0))}, 1.0f, 1.0f, nullptr, &response);
  ShadePoint sp;
  sp.p = Vec3(0), sp.n = Vec3(0, 0, 1), sp.x_axis = Vec3(1, 0, 0);
  const Vec3 v = glm::normalize(Vec3(0.5f, 0, 1));
  const Vec3 flat = shader.shade(sp, v);
  sp.horizon_lift = radians(30.0f);  // the light looked up at 75°
  const Vec3 curved = shader.shade(sp, v);
  EXPECT_LT(flat.y, 0.005f);
  EXPECT_GT(curved.y, 0.05f);
  sp.bounce = Vec3(0.1f);
  const Vec3 bounced = shader.shade(sp, v);
  EXPECT_GT(bounced.y, curved.y + 0.005f);
}

}  // namespace pelt
