// The fur's deep opacity map (render/fur_shadow.h): Beer–Lambert through a layer of strands
// above the receiver, no shadow of a receiver's own layer (the BTF's), the layers past the first
// fur, the coverage of the unit's images, and the map's size.
#include <pelt/core/rng.h>
#include <pelt/render/fur_shadow.h>
#include <pelt/render/shadow_map.h>

#include <gtest/gtest.h>

#include <cmath>

#include "directional_light.h"

namespace pelt {
namespace {

using testing::directional;

constexpr float kL = 0.05f;  // the fur height of the tests

// A square [-1, 1]^2 of the plane y = y0 (two triangles facing +y): the body the map is over.
void plate(float y0, std::vector<Vec3>& pos, std::vector<glm::uvec3>& tris) {
  const uint32_t b = uint32_t(pos.size());
  for (const Vec2 c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)}) pos.push_back(Vec3(c.x, y0, c.y));
  tris.push_back({b, b + 2, b + 1});
  tris.push_back({b, b + 3, b + 2});
}

// Strands of height kL standing on y = y0 over [-r, r]^2, tilted by `tilt`, `per_area` of them a
// unit area, each covering `area`.
std::vector<FurStrand> layer(float y0, float r, int count, float area, const Vec3& tilt, uint64_t seed) {
  Rng rng(seed);
  std::vector<FurStrand> out;
  for (int i = 0; i < count; ++i) {
    FurStrand s;
    s.root = Vec3((2 * rng.uniform() - 1) * r, y0, (2 * rng.uniform() - 1) * r);
    s.tip = s.root + kL * glm::normalize(tilt);
    s.area = area;
    out.push_back(s);
  }
  return out;
}

struct Plates {
  std::vector<Vec3> pos;
  std::vector<glm::uvec3> tris;
  Bounds bounds;
};

Plates two_plates(float upper) {
  Plates s;
  plate(0.0f, s.pos, s.tris);
  plate(upper, s.pos, s.tris);
  for (const Vec3& p : s.pos) s.bounds.extend(p);
  return s;
}

}  // namespace

// A layer of strands a few fur heights above a receiver, lit from straight above: the light
// passing is exp(-Σa / A), Σa / A the strands' area per unit area, within the sampling noise.
// Away from the layer's square, and with area 0, everything is lit.
TEST(FurShadow, LayerAboveTheReceiverPassesBeerLambert) {
  const Plates s = two_plates(0.4f);
  const Light l = directional(Vec3(0, 1, 0));
  const ShadowMap body(l, s.pos, s.tris, s.bounds, 256, {});
  const float r = 0.5f;
  for (const float density : {0.5f, 1.0f, 2.0f}) {
    // Strands hanging over y = 0.3 (4 fur heights above the receiver's own layer); their total
    // area is density x the square's.
    const int count = 20000;
    const float area = density * (2 * r) * (2 * r) / float(count);
    const FurOpacityMap fur(body.camera(), kL, layer(0.3f, r, count, area, Vec3(0, 1, 0), 7));
    double sum = 0;
    int n = 0;
    for (float x = -0.3f; x <= 0.3f; x += 0.05f)
      for (float z = -0.3f; z <= 0.3f; z += 0.05f, ++n)
        sum += fur.transmittance(Vec3(x, 0.5f * kL, z), Vec3(0, 1, 0), l.direction, 0.5f * kL);
    EXPECT_NEAR(sum / n, std::exp(-density), 0.03 * std::exp(-density) + 0.01) << "density " << density;
    // Outside the square (beyond the smoothing's reach) the light passes.
    EXPECT_EQ(fur.transmittance(Vec3(0.8f, 0.5f * kL, 0.8f), Vec3(0, 1, 0), l.direction, 0.5f * kL), 1.0f);
  }
  const FurOpacityMap none(body.camera(), kL, layer(0.3f, r, 1000, 0.0f, Vec3(0, 1, 0), 7));
  EXPECT_EQ(none.transmittance(Vec3(0, 0.5f * kL, 0), Vec3(0, 1, 0), l.direction, 0.5f * kL), 1.0f);
}

// A dense layer of the receiver's own fur, lit from above and at 60 degrees: the receiver, lifted
// into it, is not shadowed by it (the BTF holds that shade), anywhere over the layer; a second
// layer of the same fur 3 fur heights above does shadow it.
TEST(FurShadow, OwnLayerCastsNothingAnotherLayerDoes) {
  const Plates s = two_plates(0.4f);
  for (const Vec3 dir : {Vec3(0, 1, 0), Vec3(std::sqrt(3.0f), 1, 0)}) {
    const Light l = directional(dir);
    const ShadowMap body(l, s.pos, s.tris, s.bounds, 256, {});
    // Dense: 4 times the plane's area in strands, tilted 30 degrees off the normal.
    const int count = 40000;
    const float area = 4.0f * 4.0f / float(count);
    std::vector<FurStrand> own = layer(0.0f, 1.0f, count, area, Vec3(0.5f, 1, 0.2f), 3);
    const FurOpacityMap alone(body.camera(), kL, own);
    std::vector<FurStrand> both = own;
    // The second: density 0.5 (of area along the light: the strands' apparent area is their own).
    for (const FurStrand& f : layer(3 * kL, 1.0f, count, 0.5f * 4.0f / float(count), Vec3(0.5f, 1, 0.2f), 5))
      both.push_back(f);
    const FurOpacityMap covered(body.camera(), kL, both);
    float lowest_alone = 1, highest_covered = 0;
    double sum_covered = 0;
    int n = 0;
    for (float x = -0.5f; x <= 0.5f; x += 0.037f)
      for (float z = -0.5f; z <= 0.5f; z += 0.041f) {
        const Vec3 q(x, 0.5f * kL, z), up(0, 1, 0);
        lowest_alone = std::min(lowest_alone, alone.transmittance(q, up, l.direction, 0.5f * kL));
        const float t = covered.transmittance(q, up, l.direction, 0.5f * kL);
        highest_covered = std::max(highest_covered, t), sum_covered += t, ++n;
      }
    EXPECT_GT(lowest_alone, 0.98f) << "light " << dir.x;
    // Across the light's beam the layer's density is 0.5 / cos θ.
    const double expected = std::exp(-0.5 / glm::dot(Vec3(0, 1, 0), l.direction));
    EXPECT_NEAR(sum_covered / n, expected, 0.1 * expected) << "light " << dir.x;
    EXPECT_LT(highest_covered, 0.9f) << "light " << dir.x;
  }
}

// The layers: fur in front of z0 + 8 fur heights counts, fur farther behind the first is left
// to the body's map (here: a second layer 20 fur heights below the first changes nothing above
// it, and the receiver under both sees only the first).
TEST(FurShadow, FurBeyondTheLastLayerIsLeftOut) {
  const Plates s = two_plates(0.4f);
  const Light l = directional(Vec3(0, 1, 0));
  const ShadowMap body(l, s.pos, s.tris, s.bounds, 256, {});
  const int count = 20000;
  const float area = 1.0f / float(count);  // density 1 over [-0.5, 0.5]^2
  const std::vector<FurStrand> top = layer(0.3f, 0.5f, count, area, Vec3(0, 1, 0), 11);
  std::vector<FurStrand> two = top;
  for (const FurStrand& f : layer(0.3f - 20 * kL, 0.5f, count, area, Vec3(0, 1, 0), 13)) two.push_back(f);
  const FurOpacityMap one_map(body.camera(), kL, top), two_map(body.camera(), kL, two);
  const Vec3 q(0.1f, 0.3f - 30 * kL, -0.1f), n(0, 1, 0);
  EXPECT_NEAR(two_map.transmittance(q, n, l.direction, 0.5f * kL),
              one_map.transmittance(q, n, l.direction, 0.5f * kL), 1e-6f);
  EXPECT_LT(one_map.transmittance(q, n, l.direction, 0.5f * kL), 0.5f);
}

// Through the shadow map: sample() holds the body's test and the fur's factor apart, the
// visibility is their product, and a map without fur is the body's test alone.
TEST(FurShadow, ShadowMapSampleCarriesBothFactors) {
  const Plates s = two_plates(0.4f);
  const Light l = directional(Vec3(0, 1, 0));
  // The body map over the lower plate only: nothing of the body hides it.
  std::vector<Vec3> pos;
  std::vector<glm::uvec3> tris;
  plate(0.0f, pos, tris);
  ShadowMap map(l, pos, tris, s.bounds, 256, {1.5f, 1.0f, 1.5f, 0.5f * kL});
  const Vec3 p(0.05f, 0, 0.02f), n(0, 1, 0);
  EXPECT_EQ(map.sample(p, n, l.direction).fur, 1.0f);
  const uint64_t before = map.fur_revision();
  map.set_fur(std::make_unique<FurOpacityMap>(map.camera(), kL,
                                              layer(0.3f, 0.5f, 20000, 1.0f / 20000, Vec3(0, 1, 0), 2)));
  EXPECT_NE(map.fur_revision(), before);
  const ShadowMap::Sample sm = map.sample(p, n, l.direction);
  EXPECT_EQ(sm.body, 1.0f);
  EXPECT_NEAR(sm.fur, std::exp(-1.0f), 0.06f);
  EXPECT_EQ(map.visibility(p, n, l.direction), sm.body * sm.fur);
}

// Coverage of a unit's images: the share of texels at or over each threshold, averaged.
TEST(FurShadow, UnitViewCoverageAveragesTheThresholds) {
  MaterialUnit unit;
  UnitView v;
  v.image = Image(4, 1, 2);
  const float alpha[4] = {0.0f, 0.45f, 0.55f, 1.0f};
  for (int x = 0; x < 4; ++x) v.image.at(x, 0, 1) = alpha[x];
  unit.views.push_back(v);
  // 0.4: three of four; 0.5: two; 0.6: one.
  EXPECT_FLOAT_EQ(unit_view_coverage(unit, {0.4f, 0.5f, 0.6f}).at(0), 0.5f);
  EXPECT_FLOAT_EQ(unit_view_coverage(unit, {0.4f}).at(0), 0.75f);
}

// kTexelsPerHeight texels per fur height, within the bounds.
TEST(FurShadow, MapSizeFollowsTheFurHeight) {
  EXPECT_EQ(fur_map_size(2.0f, 0.08f), 100);
  EXPECT_EQ(fur_map_size(2.0f, 1.0f), FurOpacityMap::kMinSize);
  EXPECT_EQ(fur_map_size(2.0f, 1e-5f), FurOpacityMap::kMaxSize);
  EXPECT_EQ(fur_map_size(2.0f, 0.0f), FurOpacityMap::kMinSize);
}

}  // namespace pelt
