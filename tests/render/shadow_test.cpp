#include <pelt/geometry/mesh.h>
#include <pelt/render/shaders.h>
#include <pelt/render/shadow_map.h>

#include <gtest/gtest.h>

#include "../testing.h"
#include "directional_light.h"

namespace pelt {
namespace {

using testing::directional;

// A 4 x 4 floor in y = 0 and, 0.5 above it, a 0.5 x 0.5 square (both facing +y).
void floor_and_card(std::vector<Vec3>& pos, std::vector<glm::uvec3>& tris, Bounds& b) {
  pos = {Vec3(-2, 0, -2),
         Vec3(2, 0, -2),
         Vec3(2, 0, 2),
         Vec3(-2, 0, 2),
         Vec3(-0.25f, 0.5f, -0.25f),
         Vec3(0.25f, 0.5f, -0.25f),
         Vec3(0.25f, 0.5f, 0.25f),
         Vec3(-0.25f, 0.5f, 0.25f)};
  tris = {{0, 2, 1}, {0, 3, 2}, {4, 6, 5}, {4, 7, 6}};
  b = Bounds();
  for (const Vec3& p : pos) b.extend(p);
}

}  // namespace

// Acne: a sphere lit from the side has no shadowed point on its lit hemisphere, at any filter
// width (up to 3 degrees from the terminator), and its far hemisphere is in its own shadow.
TEST(ShadowMap, SphereLitFromTheSideHasNoAcne) {
  const Mesh m = load_mesh(testing::data_dir() / "meshes/sphere.obj");
  for (const Vec3 dir : {Vec3(1, 0, 0), Vec3(1, 0.7f, -0.4f)}) {
    const Light l = directional(dir);
    for (float filter : {0.0f, 1.5f, 3.0f}) {
      const ShadowMap map(l, m.positions, m.triangles, m.bounds(), 1024, {filter, 1.0f, 1.5f});
      ASSERT_FALSE(map.empty());
      int lit_side = 0, dark_side = 0;
      for (size_t i = 0; i < m.positions.size(); ++i) {
        const float c = glm::dot(m.normals[i], l.direction);
        const float v = map.visibility(m.positions[i], m.normals[i], l.direction);
        // The lit hemisphere, but for the last 3 degrees before the terminator (where the widest
        // filter reaches over the horizon; the light there is cos 87° = 0.05 of its full value).
        if (c > 0.05f) {
          ++lit_side;
          EXPECT_EQ(v, 1.0f) << "vertex " << i << " n.l " << c << " filter " << filter;
        } else if (c < -0.3f) {
          ++dark_side;
          EXPECT_EQ(v, 0.0f) << "vertex " << i << " n.l " << c;
        }
      }
      EXPECT_GT(lit_side, 100);
      EXPECT_GT(dark_side, 100);
    }
  }
}

// Peter-panning and placement: a card over a floor, lit at 45 degrees, shadows the floor where
// the geometry says ([-0.75, -0.25] in x along z = 0), its edges within two texels, the
// penumbra no wider than the filter.
TEST(ShadowMap, CardShadowEdgeLiesWhereGeometrySays) {
  std::vector<Vec3> pos;
  std::vector<glm::uvec3> tris;
  Bounds b;
  floor_and_card(pos, tris, b);
  const Light l = directional(Vec3(1, 1, 0));
  const int size = 512;
  const ShadowMap map(l, pos, tris, b, size, {1.5f, 1.0f, 1.5f});
  const float texel = 2.0f * b.radius() / float(size);
  // The floor's visibility along x, and where it crosses 1/2 going in and coming out.
  float in = 1e9f, out = -1e9f, prev = 1.0f;
  const Vec3 n(0, 1, 0);
  for (float x = -1.5f; x <= 1.5f; x += 0.25f * texel) {
    const float v = map.visibility(Vec3(x, 0, 0), n, l.direction);
    if (prev >= 0.5f && v < 0.5f) in = std::min(in, x);
    if (prev < 0.5f && v >= 0.5f) out = std::max(out, x);
    prev = v;
  }
  EXPECT_NEAR(in, -0.75f, 2 * texel);
  EXPECT_NEAR(out, -0.25f, 2 * texel);
  EXPECT_EQ(map.visibility(Vec3(-0.5f, 0, 0), n, l.direction), 0.0f);
  EXPECT_EQ(map.visibility(Vec3(0.5f, 0, 0), n, l.direction), 1.0f);
  // The card's own top is lit.
  EXPECT_EQ(map.visibility(Vec3(0, 0.5f, 0), n, l.direction), 1.0f);
  // The soft edge: between the fully lit and fully dark ends, the filter box (2 * 1.5 texels,
  // plus the texel it starts in) as it lands on the floor at 45 degrees (a map texel covers
  // sqrt(2) texels of floor).
  float first_dark = 1e9f, last_lit = -1e9f;
  for (float x = -1.0f; x <= -0.5f; x += 0.25f * texel) {
    const float v = map.visibility(Vec3(x, 0, 0), n, l.direction);
    if (v == 1.0f) last_lit = x;
    if (v == 0.0f) first_dark = std::min(first_dark, x);
  }
  EXPECT_LT(first_dark - last_lit, (2 * 1.5f + 2) * std::sqrt(2.0f) * texel);
  EXPECT_GT(first_dark - last_lit, 2 * texel);
}

// A point light above the card casts a larger shadow (the projection from the light); a point
// light inside the bounds gets no map.
TEST(ShadowMap, PointLightShadowIsTheCentralProjection) {
  std::vector<Vec3> pos;
  std::vector<glm::uvec3> tris;
  Bounds b;
  floor_and_card(pos, tris, b);
  Light l;
  l.type = LightType::Point;
  l.position = Vec3(0, 4, 0);
  const ShadowMap map(l, pos, tris, b, 1024, {1.0f, 1.0f, 1.5f});
  ASSERT_FALSE(map.empty());
  // The card's shadow on the floor: half-width 0.25 * 4 / 3.5.
  const float edge = 0.25f * 4.0f / 3.5f;
  const Vec3 n(0, 1, 0);
  auto vis = [&](float x) {
    return map.visibility(Vec3(x, 0, 0), n, glm::normalize(l.position - Vec3(x, 0, 0)));
  };
  EXPECT_EQ(vis(0.0f), 0.0f);
  EXPECT_EQ(vis(edge - 0.03f), 0.0f);
  EXPECT_EQ(vis(edge + 0.03f), 1.0f);
  EXPECT_EQ(vis(1.0f), 1.0f);
  Light inside = l;
  inside.position = Vec3(0, 0.2f, 0);
  EXPECT_TRUE(ShadowMap(inside, pos, tris, b, 64, {}).empty());
}

// The Lambert shader: a light's shadow map removes its contribution and reports the state.
TEST(ShadowMap, LambertShaderUsesTheMap) {
  std::vector<Vec3> pos;
  std::vector<glm::uvec3> tris;
  Bounds b;
  floor_and_card(pos, tris, b);
  Light l = directional(Vec3(1, 1, 0));
  const ShadowMap map(l, pos, tris, b, 512, {});
  l.shadow = &map;
  const LambertShader shader({l}, 0.8f, 0.08f);
  ShadePoint sp;
  sp.n = Vec3(0, 1, 0);
  uint32_t state = 7;
  sp.p = Vec3(-0.5f, 0, 0);
  EXPECT_NEAR(shader.shade_tracked(sp, Vec3(0, 1, 0), state).x, 0.08f * 0.8f, 1e-6f);
  EXPECT_EQ(state, 0u);
  sp.p = Vec3(0.5f, 0, 0);
  EXPECT_GT(shader.shade_tracked(sp, Vec3(0, 1, 0), state).x, 0.5f);
  EXPECT_EQ(state, 1u);
}

}  // namespace pelt
