#include <pelt/core/rng.h>
#include <pelt/raster/camera.h>
#include <pelt/raster/rasterizer.h>
#include <pelt/raster/tiles.h>

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <map>
#include <set>

namespace pelt {
namespace {

std::vector<ScreenTriangle> tri_px(float x0, float y0, float x1, float y1, float x2, float y2, int W = 32,
                                   int H = 32) {
  int64_t x[3] = {snap(x0), snap(x1), snap(x2)}, y[3] = {snap(y0), snap(y1), snap(y2)};
  float z[3] = {0.5f, 0.5f, 0.5f}, iw[3] = {1, 1, 1};
  ScreenTriangle t;
  std::vector<ScreenTriangle> out;
  if (setup_fixed(W, H, x, y, z, iw, t)) out.push_back(t);
  return out;
}

std::map<std::pair<int, int>, int> cover(const std::vector<ScreenTriangle>& tris, int W = 32, int H = 32) {
  std::map<std::pair<int, int>, int> hits;
  for (const auto& t : tris)
    rasterize(t, PixelRect{0, 0, W, H}, [&](int x, int y, float, float, float) { hits[{x, y}]++; });
  return hits;
}

}  // namespace

TEST(Rasterizer, AxisAlignedQuadFillsExactlyItsPixels) {
  // A quad from (2, 2) to (6, 5) in pixel units covers the centres of pixels x 2..5, y 2..4.
  auto tris = tri_px(2, 2, 6, 2, 6, 5);
  auto b = tri_px(2, 2, 6, 5, 2, 5);
  tris.insert(tris.end(), b.begin(), b.end());
  const auto hits = cover(tris);
  EXPECT_EQ(hits.size(), 12u);
  for (int y = 2; y < 5; ++y)
    for (int x = 2; x < 6; ++x) EXPECT_EQ(hits.count({x, y}) ? hits.at({x, y}) : 0, 1) << x << "," << y;
}

TEST(Rasterizer, TopLeftRuleOnPixelCentres) {
  // Edges through pixel centres: a quad from (2.5, 2.5) to (5.5, 4.5) owns its top and left
  // edges' centres only: x 2..4, y 2..3.
  auto tris = tri_px(2.5f, 2.5f, 5.5f, 2.5f, 5.5f, 4.5f);
  auto b = tri_px(2.5f, 2.5f, 5.5f, 4.5f, 2.5f, 4.5f);
  tris.insert(tris.end(), b.begin(), b.end());
  const auto hits = cover(tris);
  std::set<std::pair<int, int>> expect;
  for (int y = 2; y < 4; ++y)
    for (int x = 2; x < 5; ++x) expect.insert({x, y});
  std::set<std::pair<int, int>> got;
  for (auto& [p, n] : hits) {
    got.insert(p);
    EXPECT_EQ(n, 1);
  }
  EXPECT_EQ(got, expect);
}

TEST(Rasterizer, SharedEdgesNeitherGapNorOverlap) {
  // A jittered grid of vertices, triangulated: every pixel centre inside the grid's hull is
  // covered exactly once.
  Rng rng(5);
  const int n = 6;
  Vec2 v[n + 1][n + 1];
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool border = i == 0 || j == 0 || i == n || j == n;
      v[j][i] = Vec2(2 + i * 4.5f, 2 + j * 4.5f) +
                (border ? Vec2(0) : Vec2(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1));
    }
  std::vector<ScreenTriangle> tris;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      for (auto& t :
           tri_px(v[j][i].x, v[j][i].y, v[j][i + 1].x, v[j][i + 1].y, v[j + 1][i + 1].x, v[j + 1][i + 1].y))
        tris.push_back(t);
      for (auto& t :
           tri_px(v[j][i].x, v[j][i].y, v[j + 1][i + 1].x, v[j + 1][i + 1].y, v[j + 1][i].x, v[j + 1][i].y))
        tris.push_back(t);
    }
  const auto hits = cover(tris);
  const float lo = 2, hi = 2 + n * 4.5f;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const float cx = x + 0.5f, cy = y + 0.5f;
      const int h = hits.count({x, y}) ? hits.at({x, y}) : 0;
      if (cx > lo && cx < hi && cy > lo && cy < hi)
        EXPECT_EQ(h, 1) << x << "," << y;
      else
        EXPECT_EQ(h, 0) << x << "," << y;
    }
}

TEST(Rasterizer, PerspectiveCorrectBarycentrics) {
  // A triangle receding in depth: the interpolated world position of each fragment must lie on
  // the camera ray through the pixel centre.
  CameraDesc d;
  d.eye = Vec3(0, 0, 3);
  d.target = Vec3(0, 0, 0);
  d.fov_deg = 60;
  Bounds b;
  b.extend(Vec3(-1, -1, -5)), b.extend(Vec3(1, 1, 1));
  const Camera cam = make_camera(d, b, 64, 64);
  const Vec3 P[3] = {Vec3(-1, -1, 0), Vec3(1, -1, -4), Vec3(0, 1, -1)};
  std::vector<ScreenTriangle> tris;
  ASSERT_EQ(setup_triangle(cam, cam.to_clip(P[0]), cam.to_clip(P[1]), cam.to_clip(P[2]), tris), 1);
  int n = 0;
  rasterize(tris[0], PixelRect{0, 0, 64, 64}, [&](int x, int y, float, float b1, float b2) {
    const Vec3 p = (1 - b1 - b2) * P[0] + b1 * P[1] + b2 * P[2];
    const Vec3 s = cam.clip_to_screen(cam.to_clip(p));
    EXPECT_NEAR(s.x, x + 0.5f, 2e-3f);
    EXPECT_NEAR(s.y, y + 0.5f, 2e-3f);
    ++n;
  });
  EXPECT_GT(n, 100);
}

TEST(Rasterizer, NearPlaneClippingKeepsOriginalBarycentrics) {
  CameraDesc d;
  d.eye = Vec3(0, 0, 0.5f);
  d.target = Vec3(0, 0, 0);
  Bounds b;
  b.extend(Vec3(-1, -1, -1)), b.extend(Vec3(1, 1, 1));
  const Camera cam = make_camera(d, b, 64, 64);
  // One vertex behind the eye.
  const Vec3 P[3] = {Vec3(-0.5f, -0.3f, -1), Vec3(0.5f, -0.3f, -1), Vec3(0, 0.2f, 2)};
  std::vector<ScreenTriangle> tris;
  const int n = setup_triangle(cam, cam.to_clip(P[0]), cam.to_clip(P[1]), cam.to_clip(P[2]), tris);
  ASSERT_GE(n, 1);
  int frags = 0;
  for (const auto& t : tris) {
    EXPECT_TRUE(t.clipped);
    rasterize(t, PixelRect{0, 0, 64, 64}, [&](int x, int y, float z, float b1, float b2) {
      const Vec3 p = (1 - b1 - b2) * P[0] + b1 * P[1] + b2 * P[2];
      EXPECT_LT(glm::dot(p - cam.eye, cam.forward), cam.far_plane);
      EXPECT_GT(glm::dot(p - cam.eye, cam.forward), cam.near_plane * 0.99f);
      const Vec3 s = cam.clip_to_screen(cam.to_clip(p));
      EXPECT_NEAR(s.x, x + 0.5f, 5e-2f);
      EXPECT_NEAR(s.y, y + 0.5f, 5e-2f);
      EXPECT_GE(z, 0.0f);
      EXPECT_LE(z, 1.0f);
      ++frags;
    });
  }
  EXPECT_GT(frags, 50);
}

TEST(Tiles, BinsEveryOverlapInOrder) {
  TileGrid g;
  g.reset(100, 70, 32);
  EXPECT_EQ(g.tile_count(), 4 * 3);
  std::vector<PixelRect> boxes = {{0, 0, 10, 10}, {30, 30, 40, 40}, {95, 65, 100, 70}, {5, 5, 5, 9}};
  g.bin(boxes.size(), [&](size_t i) { return boxes[i]; });
  auto items = [&](int t) { return std::vector<uint32_t>(g.begin(t), g.end(t)); };
  EXPECT_EQ(items(0), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(items(1), (std::vector<uint32_t>{1}));
  EXPECT_EQ(items(4), (std::vector<uint32_t>{1}));
  EXPECT_EQ(items(5), (std::vector<uint32_t>{1}));
  EXPECT_EQ(items(11), (std::vector<uint32_t>{2}));
  EXPECT_EQ(items(10), (std::vector<uint32_t>{2}));  // x 95 is still in the third column
  EXPECT_EQ(g.total_entries(), 7u);
}

}  // namespace pelt

namespace pelt {

TEST(Rasterizer, QuadSpansCoverExactlyItsTwoTriangles) {
  // rasterize_quad walks exact spans from the edge functions; its pixels must be the union of
  // the quad's two triangles under the same fill rule, for convex quads of any orientation,
  // with corners on pixel centres and edges, and clipped to a rectangle anywhere.
  Rng rng(11);
  int tested = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vec2 c(16 + rng.uniform() * 8, 16 + rng.uniform() * 8);
    const float a = rng.uniform() * 6.2832f, r0 = 2 + rng.uniform() * 12, r1 = 2 + rng.uniform() * 12;
    Vec2 p[4];
    for (int k = 0; k < 4; ++k) {
      const float ang = a + k * 1.5708f + (rng.uniform() - 0.5f) * 0.6f;
      const float rad = (k % 2 ? r1 : r0) * (0.8f + 0.4f * rng.uniform());
      p[k] = c + rad * Vec2(std::cos(ang), std::sin(ang));
      if (trial % 3 == 0) p[k] = glm::floor(p[k]) + 0.5f;  // corners on pixel centres
    }
    if (trial % 2) std::swap(p[1], p[3]);  // the other orientation
    int32_t qx[4], qy[4];
    float qz[4] = {0.5f, 0.5f, 0.5f, 0.5f}, qw[4] = {1, 1, 1, 1};
    for (int k = 0; k < 4; ++k) qx[k] = int32_t(snap(p[k].x)), qy[k] = int32_t(snap(p[k].y));
    const PixelRect rect{int(rng.uniform() * 20), int(rng.uniform() * 20), 24 + int(rng.uniform() * 16),
                         24 + int(rng.uniform() * 16)};
    std::set<std::pair<int, int>> quad;
    const bool convex =
        rasterize_quad(qx, qy, qz, qw, PixelRect{0, 0, 48, 48}, rect, [&](int x, int y, float, float, float) {
          EXPECT_TRUE(quad.insert({x, y}).second) << "pixel drawn twice";
        });
    if (!convex) continue;
    ++tested;
    std::set<std::pair<int, int>> tris;
    for (int half = 0; half < 2; ++half) {
      const int i1 = half == 0 ? 1 : 2, i2 = half == 0 ? 2 : 3;
      int64_t x[3] = {qx[0], qx[i1], qx[i2]}, y[3] = {qy[0], qy[i1], qy[i2]};
      float z[3] = {0.5f, 0.5f, 0.5f}, iw[3] = {1, 1, 1};
      ScreenTriangle t;
      if (setup_fixed(48, 48, x, y, z, iw, t))
        rasterize(t, rect, [&](int xx, int yy, float, float, float) { tris.insert({xx, yy}); });
    }
    EXPECT_EQ(quad, tris) << "trial " << trial;
  }
  EXPECT_GT(tested, 300);
}

TEST(Rasterizer, FourAtATimeGivesTheScalarFragmentsBitForBit) {
  // rasterize_screen4 must hand out exactly rasterize_screen's fragments, values bit for bit, in
  // the same order: narrow and wide triangles, rectangles anywhere, and triangles reaching far
  // into the guard band, whose edge functions exceed 2^53 (the path converting lane by lane).
  using Frag = std::array<uint32_t, 5>;
  auto bits = [](float v) { return std::bit_cast<uint32_t>(v); };
  Rng rng(5);
  int far_out = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const bool huge = trial % 10 == 0;
    // Narrow triangles (at most 8 pixels wide: tested per pixel in lanes) and wider ones (spans).
    const float spread = huge             ? float(1 << 19)
                         : trial % 3 == 0 ? 2 + rng.uniform() * 60
                         : trial % 3 == 1 ? 1 + rng.uniform() * 3
                                          : 2 + rng.uniform() * 12;
    int64_t x[3], y[3];
    float z[3], iw[3];
    for (int k = 0; k < 3; ++k) {
      float px = 32 + (rng.uniform() - 0.5f) * 2 * spread, py = 32 + (rng.uniform() - 0.5f) * 2 * spread;
      if (trial % 4 == 1) px = std::round(2 * px) / 2, py = std::round(2 * py) / 2;  // edges through centres
      x[k] = snap(px), y[k] = snap(py);
      z[k] = rng.uniform(), iw[k] = 0.5f + rng.uniform();
    }
    ScreenTriangle t;
    if (!setup_fixed(64, 64, x, y, z, iw, t)) continue;
    far_out += huge;
    const PixelRect rect{int(rng.uniform() * 24), int(rng.uniform() * 24), 32 + int(rng.uniform() * 32),
                         32 + int(rng.uniform() * 32)};
    std::vector<Frag> scalar, four;
    rasterize_screen(t, rect, [&](int px, int py, float fz, float l1, float l2) {
      scalar.push_back({uint32_t(px), uint32_t(py), bits(fz), bits(l1), bits(l2)});
    });
    rasterize_screen4(t, rect, [&](int px, int py, I4 mask, F4 fz, F4 l1, F4 l2) {
      for (int i = 0; i < 4; ++i)
        if (mask[i]) four.push_back({uint32_t(px + i), uint32_t(py), bits(fz[i]), bits(l1[i]), bits(l2[i])});
    });
    EXPECT_EQ(four, scalar) << "trial " << trial;
  }
  EXPECT_GT(far_out, 10);
}

}  // namespace pelt
