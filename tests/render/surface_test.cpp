#include <pelt/render/composite.h>
#include <pelt/render/shaders.h>
#include <pelt/render/surface_pass.h>

#include <gtest/gtest.h>

#include <atomic>

#include "ortho_camera.h"
#include "surface_tile.h"

namespace pelt {
namespace {

// A unit square in z = 0 facing +z, seen orthographically from +z: pixels are 1/16 wide.
SurfaceGeometry square() {
  SurfaceGeometry g;
  g.positions = {Vec3(-0.5f, -0.5f, 0), Vec3(0.5f, -0.5f, 0), Vec3(0.5f, 0.5f, 0), Vec3(-0.5f, 0.5f, 0)};
  g.normals.assign(4, Vec3(0, 0, 1));
  g.x_axes.assign(4, Vec3(1, 0, 0));
  g.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
  return g;
}

Camera ortho(int n) {
  return testing::ortho_camera(3.0f, 2.0f, n);
}

// A shader affine in the position, which bilinear interpolation on a plane reproduces, counting
// its calls.
class AffineShader final : public SurfaceShader {
 public:
  Vec3 shade(const ShadePoint& sp, const Vec3&) const override {
    ++calls;
    return Vec3(0.5f + 0.4f * sp.p.x, 0.5f + 0.3f * sp.p.y, 0.5f + 0.5f * sp.p.z);
  }
  mutable std::atomic<int> calls{0};
};

// A constant shading, counting its calls.
class ConstantShader final : public SurfaceShader {
 public:
  Vec3 shade(const ShadePoint&, const Vec3&) const override {
    ++calls;
    return Vec3(0.25f, 0.5f, 0.75f);
  }
  mutable std::atomic<int> calls{0};
};

}  // namespace

TEST(SurfacePass, CoversTheSquareAndShadesLambert) {
  const Camera cam = ortho(32);
  LightDesc ld;
  ld.direction = glm::normalize(Vec3(0, 0.6f, 0.8f));
  LambertShader shader(make_lights({ld}), 1.0f, 0.0f);
  MeshRasterScratch scratch;
  SurfaceLayer layer;
  surface_pass(cam, square(), shader, scratch, layer);
  int covered = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const bool in = x >= 8 && x < 24 && y >= 8 && y < 24;  // [-0.5, 0.5] of [-1, 1] in 32 px
      EXPECT_EQ(layer.color.at(x, y, 3), in ? 1.0f : 0.0f) << x << "," << y;
      if (in) {
        EXPECT_NEAR(layer.color.at(x, y, 0), 0.8f, 1e-5f);  // n . l
        EXPECT_TRUE(std::isfinite(layer.depth.at(x, y, 0)));
      } else {
        EXPECT_TRUE(std::isinf(layer.depth.at(x, y, 0)));
      }
      covered += in;
    }
  EXPECT_EQ(covered, 256);
}

TEST(Composite, PerPixelIsTheProductOverTheBackground) {
  Image surface(2, 1, 4), pattern(2, 1, 2);
  float* s0 = surface.pixel(0, 0);
  s0[0] = 0.5f, s0[1] = 0.25f, s0[2] = 1.0f, s0[3] = 1.0f;
  pattern.at(0, 0, 0) = 0.8f, pattern.at(0, 0, 1) = 1.0f;
  pattern.at(1, 0, 0) = 0.0f, pattern.at(1, 0, 1) = 0.0f;
  const Image out = composite_per_pixel(surface, pattern, Vec4(0.1f, 0.2f, 0.3f, 1.0f));
  EXPECT_NEAR(out.at(0, 0, 0), 0.4f, 1e-6f);
  EXPECT_NEAR(out.at(0, 0, 1), 0.2f, 1e-6f);
  EXPECT_NEAR(out.at(0, 0, 2), 0.8f, 1e-6f);
  EXPECT_NEAR(out.at(1, 0, 2), 0.3f, 1e-6f);  // background where nothing drew
  // Partial coverage over a transparent background keeps straight colour and alpha = coverage.
  pattern.at(0, 0, 1) = 2.0f / 3.0f;
  const Image t = composite_per_pixel(surface, pattern, Vec4(0));
  EXPECT_NEAR(t.at(0, 0, 3), 2.0f / 3.0f, 1e-6f);
  EXPECT_NEAR(t.at(0, 0, 0), 0.4f, 1e-6f);
}

TEST(Composite, FillsTheSilhouetteBeyondTheSurface) {
  // The pattern covers a pixel next to the surface's edge: it takes the neighbour's colour
  // instead of black.
  Image surface(3, 1, 4, 0.0f), pattern(3, 1, 2, 0.0f);
  float* s = surface.pixel(0, 0);
  s[0] = s[1] = s[2] = 0.5f, s[3] = 1;
  pattern.at(1, 0, 0) = 1.0f, pattern.at(1, 0, 1) = 1.0f;
  const Image out = composite_per_pixel(surface, pattern, Vec4(1));
  EXPECT_NEAR(out.at(1, 0, 0), 0.5f, 1e-6f);
}

}  // namespace pelt

namespace pelt {

TEST(SurfacePass, BackFacesInFrontOfFrontFacesStillWin) {
  // The mesh passes draw front faces first and skip back faces behind the tile's farthest depth.
  // A back face nearer than a front face (an open, curled mesh) must still be the one seen, and
  // one behind must not be: the same depths as drawing every triangle.
  const Camera cam = ortho(32);
  SurfaceGeometry g;
  // Far square facing the eye (z = -0.5, counter-clockwise from +z) and a near one facing away
  // (z = 0.5, clockwise), half as wide, then a back-facing one behind everything (z = -0.9).
  g.positions = {Vec3(-0.5f, -0.5f, -0.5f), Vec3(0.5f, -0.5f, -0.5f),   Vec3(0.5f, 0.5f, -0.5f),
                 Vec3(-0.5f, 0.5f, -0.5f),  Vec3(-0.25f, -0.25f, 0.5f), Vec3(-0.25f, 0.25f, 0.5f),
                 Vec3(0.25f, 0.25f, 0.5f),  Vec3(0.25f, -0.25f, 0.5f),  Vec3(-0.9f, -0.9f, -0.9f),
                 Vec3(-0.9f, 0.9f, -0.9f),  Vec3(0.9f, 0.9f, -0.9f),    Vec3(0.9f, -0.9f, -0.9f)};
  g.normals.assign(12, Vec3(0, 0, 1));
  g.x_axes.assign(12, Vec3(1, 0, 0));
  g.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3),  glm::uvec3(4, 5, 6),
                 glm::uvec3(4, 6, 7), glm::uvec3(8, 9, 10), glm::uvec3(8, 10, 11)};
  WhiteShader shader;
  MeshRasterScratch scratch;
  SurfaceLayer layer;
  surface_pass(cam, g, shader, scratch, layer);
  DepthImage depth;
  depth_pass(cam, g, scratch, depth);
  const float z_near = cam.clip_to_screen(cam.to_clip(Vec3(0, 0, 0.5f))).z;
  const float z_far = cam.clip_to_screen(cam.to_clip(Vec3(0, 0, -0.5f))).z;
  const float z_back = cam.clip_to_screen(cam.to_clip(Vec3(0, 0, -0.9f))).z;
  EXPECT_NEAR(layer.depth.at(16, 16, 0), z_near, 1e-5f);  // the near back face
  EXPECT_NEAR(depth.at(16, 16, 0), z_near, 1e-5f);
  EXPECT_NEAR(layer.depth.at(9, 9, 0), z_far, 1e-5f);  // only the far front face (and the back one behind)
  EXPECT_NEAR(depth.at(9, 9, 0), z_far, 1e-5f);
  EXPECT_NEAR(layer.depth.at(2, 2, 0), z_back, 1e-5f);  // only the back face behind
  EXPECT_EQ(layer.color.at(16, 16, 3), 1.0f);
}

}  // namespace pelt

namespace pelt {

TEST(SurfacePass, LatticeShadingInterpolatesAPlaneExactly) {
  // A plane filling most of a 70 x 70 view (not a multiple of the lattices, several tiles): rates
  // 4 and 8 shade about one pixel in 16 or 64 inside and, for a shading affine in the position,
  // match per-pixel shading; the image does not depend on the tile size (cells and corners are
  // shared across tiles).
  const Camera cam = ortho(70);
  SurfaceGeometry g = square();
  for (Vec3& p : g.positions) p *= 1.8f;
  MeshRasterScratch scratch;
  AffineShader per_pixel_shader;
  SurfaceLayer full;
  surface_pass(cam, g, per_pixel_shader, scratch, full, 64, 1);
  int calls_at_4 = 0;
  for (int rate : {4, 8}) {
    AffineShader lattice_shader, small_tiles_shader;
    SurfaceLayer lattice, small_tiles;
    surface_pass(cam, g, lattice_shader, scratch, lattice, 64, rate);
    surface_pass(cam, g, small_tiles_shader, scratch, small_tiles, 16, rate);
    // Pixels of 4x4 cells whose corners all see the plane are interpolated (from those corners or
    // an 8x8 cell's), exactly for this shading; the others (at the plane's edges) are shaded per
    // 2x2 block, within a pixel's change.
    auto seen = [&](int x, int y) { return x < 70 && y < 70 && full.color.at(x, y, 3) > 0; };
    int covered = 0, interpolated = 0;
    for (int y = 0; y < 70; ++y)
      for (int x = 0; x < 70; ++x) {
        covered += seen(x, y);
        const int cx = x / 4 * 4, cy = y / 4 * 4;
        const bool cell = seen(cx, cy) && seen(cx + 4, cy) && seen(cx, cy + 4) && seen(cx + 4, cy + 4);
        interpolated += cell;
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(lattice.color.at(x, y, c), full.color.at(x, y, c), cell ? 1e-5f : 0.02f)
              << "rate " << rate << " at " << x << "," << y;
      }
    EXPECT_GT(interpolated, covered / 2);
    EXPECT_EQ(per_pixel_shader.calls, covered);
    EXPECT_LT(lattice_shader.calls, covered / 6);  // 2x2 blocks alone would take a quarter
    if (rate == 4) calls_at_4 = lattice_shader.calls;
    if (rate == 8) {
      EXPECT_LT(lattice_shader.calls, calls_at_4 * 3 / 4);
    }
    EXPECT_EQ(lattice.color.data(), small_tiles.color.data()) << rate;
    EXPECT_EQ(lattice.depth.data(), small_tiles.depth.data()) << rate;
    // A lattice point on a tile's border is shaded once, by one of the tiles beside it: the
    // shading calls do not depend on the tile size either.
    EXPECT_EQ(small_tiles_shader.calls, lattice_shader.calls) << rate;
  }
}

TEST(SurfacePass, DepthIsWrittenOnlyWhenAsked) {
  // Without write_depth the colour is the same and the depth image is left empty (the renderer
  // skips it when a separate prepass gives the pattern pass its depth).
  const Camera cam = ortho(40);
  const SurfaceGeometry g = square();
  MeshRasterScratch scratch;
  AffineShader shader;
  SurfaceLayer with, without;
  without.depth.reshape(8, 8, 1);  // a stale image from an earlier frame
  surface_pass(cam, g, shader, scratch, with, 64, 8, true);
  surface_pass(cam, g, shader, scratch, without, 64, 8, false);
  EXPECT_EQ(with.color.data(), without.color.data());
  EXPECT_EQ(with.depth.width(), 40);
  EXPECT_TRUE(std::isfinite(with.depth.at(20, 20, 0)));
  EXPECT_TRUE(without.depth.data().empty());
}

TEST(SurfacePass, LatticeCellsWithSomethingElseInsideAreShadedFiner) {
  // A small square in front of the plane covers pixels 5 and 6 of a row and a column, inside the
  // cell [4, 8) x [4, 8) but none of its corners: those pixels must show the near square's own
  // shading, not the plane's interpolated from the corners.
  const Camera cam = ortho(32);
  SurfaceGeometry g = square();
  const float lo = -1.0f + 5.2f / 16.0f, hi = -1.0f + 6.8f / 16.0f;  // pixel centres 5.5 and 6.5 of 32
  const uint32_t b = uint32_t(g.positions.size());
  for (const Vec3& p : {Vec3(lo, lo, 0.5f), Vec3(hi, lo, 0.5f), Vec3(hi, hi, 0.5f), Vec3(lo, hi, 0.5f)}) {
    g.positions.push_back(p);
    g.normals.push_back(Vec3(0, 0, 1));
    g.x_axes.push_back(Vec3(1, 0, 0));
  }
  for (Vec3& p : g.positions)
    if (p.z == 0) p *= 1.8f;
  g.triangles.push_back(glm::uvec3(b, b + 1, b + 2));
  g.triangles.push_back(glm::uvec3(b, b + 2, b + 3));
  MeshRasterScratch scratch;
  AffineShader per_pixel_shader;
  SurfaceLayer full;
  surface_pass(cam, g, per_pixel_shader, scratch, full, 64, 1);
  const float z_near = cam.clip_to_screen(cam.to_clip(Vec3(0, 0, 0.5f))).z;
  for (int rate : {4, 8}) {
    AffineShader lattice_shader;
    SurfaceLayer lattice;
    surface_pass(cam, g, lattice_shader, scratch, lattice, 64, rate);
    int near = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        if (std::abs(full.depth.at(x, y, 0) - z_near) > 1e-5f) continue;
        ++near;
        // Inside the cell, and shaded as the near square (its own z), not as the plane.
        EXPECT_TRUE(x >= 5 && x <= 6) << x;
        EXPECT_NEAR(full.color.at(x, y, 2), 0.75f, 1e-5f);
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(lattice.color.at(x, y, c), full.color.at(x, y, c), 1e-5f)
              << rate << ": " << x << "," << y;
      }
    EXPECT_EQ(near, 4);
  }
}

}  // namespace pelt

namespace pelt {

TEST(SurfacePass, LatticeCellsAtGrazingViewsKeptWhereTheCentreAgrees) {
  // A large plane seen in perspective from close by and low: the view's elevation changes by
  // many degrees per cell, so the view-cosine test fails almost everywhere. Cells are then kept
  // where their interpolation predicts the exact shading at their centre: for a shading that
  // does not vary, nearly everywhere (far fewer calls than 2x2 blocks, the same image); for the
  // affine one, where the perspective leaves it nearly linear, with no larger error than the
  // 2x2 blocks'.
  CameraDesc d;
  d.eye = Vec3(0, -0.8f, 0.35f), d.target = Vec3(0, 0.6f, 0);
  d.fov_deg = 110;
  Bounds b;
  b.extend(Vec3(-1)), b.extend(Vec3(1));
  const Camera cam = make_camera(d, b, 64, 64);
  SurfaceGeometry g = square();
  for (Vec3& p : g.positions) p *= 8.0f;
  MeshRasterScratch scratch;
  ConstantShader constant_blocks, constant_lattice;
  SurfaceLayer blocks, lattice;
  surface_pass(cam, g, constant_blocks, scratch, blocks, 64, 2);
  surface_pass(cam, g, constant_lattice, scratch, lattice, 64, 8);
  EXPECT_GT(constant_blocks.calls, 64 * 64 / 4 / 2);                 // the plane fills most of the view
  EXPECT_LT(constant_lattice.calls * 3, constant_blocks.calls * 2);  // without the centre check: more
  EXPECT_EQ(lattice.color.data(), blocks.color.data());

  AffineShader per_pixel_shader, block_shader, lattice_shader;
  SurfaceLayer full;
  surface_pass(cam, g, per_pixel_shader, scratch, full, 64, 1);
  surface_pass(cam, g, block_shader, scratch, blocks, 64, 2);
  surface_pass(cam, g, lattice_shader, scratch, lattice, 64, 8);
  auto worst = [&](const SurfaceLayer& l) {
    float w = 0;
    for (size_t i = 0; i < full.color.pixel_count(); ++i)
      for (int c = 0; c < 4; ++c)
        w = std::max(w, std::abs(l.color.data()[i * 4 + c] - full.color.data()[i * 4 + c]));
    return w;
  };
  EXPECT_LT(lattice_shader.calls, block_shader.calls);
  EXPECT_LE(worst(lattice), worst(blocks) + 0.005f);
}

}  // namespace pelt

namespace pelt {

// The surface pass's per-tile stages, one at a time (surface_tile.h).
TEST(SurfaceStages, ACellOnTheSquareIsInterpolatedAndOneOverItsEdgeSplits) {
  using namespace surface_detail;
  const Camera cam = ortho(32);  // the square covers pixels [8, 24) x [8, 24)
  const SurfaceGeometry g = square();
  MeshRasterScratch scratch;
  prepare_mesh_raster(cam, g.positions, g.triangles, false, 32, scratch, 1);
  AffineShader shader;
  Image color(32, 32, 4);
  int tiles = 0;
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, const PixelRect& dr, auto&& fragments) {
    ++tiles;
    Visibility vis(dr);
    ASSERT_TRUE(vis.draw(fragments));
    EXPECT_EQ(vis.hit(2, 2).tri, ~0u);  // background
    EXPECT_NE(vis.hit(12, 12).tri, ~0u);
    FrameLattice lattice;
    lattice.start(32, 32);
    SurfaceTileShading s(cam, g, shader, scratch, vis, r, dr, color, &lattice);
    EXPECT_FALSE(s.cell(4, 4, 8));  // its corner (4, 4) sees no surface
    const int before = shader.calls;
    ASSERT_TRUE(s.cell(8, 8, 8));  // inside: interpolated from its four corners
    EXPECT_EQ(shader.calls - before, 4);
    // The affine shading, reproduced by the interpolation.
    Image exact(32, 32, 4);
    SurfaceTileShading(cam, g, shader, scratch, vis, r, dr, exact).per_pixel(8, 8, 16, 16);
    for (int y = 8; y < 16; ++y)
      for (int x = 8; x < 16; ++x)
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(color.at(x, y, c), exact.at(x, y, c), 1e-5f) << x << "," << y;
    // A 2x2 block on one triangle: shaded once.
    const int calls = shader.calls;
    s.block2(18, 10);
    EXPECT_EQ(shader.calls - calls, 1);
    EXPECT_EQ(color.at(19, 11, 3), 1.0f);
  });
  EXPECT_EQ(tiles, 1);
}

}  // namespace pelt

namespace pelt {
namespace {
// Shades 1 where the normal it is given points to the +z side of the plane it was built facing,
// 0 where it was turned over.
class NormalSideShader final : public SurfaceShader {
 public:
  Vec3 shade(const ShadePoint& sp, const Vec3&) const override { return Vec3(sp.n.z > 0 ? 1.0f : 0.0f); }
};
}  // namespace

// Which shading normal a pixel gets: a triangle facing the eye keeps its interpolated normal even
// where that normal faces a little away (the silhouette of a smooth, closed mesh: turning it over
// put every light below its horizon, a black rim), and a triangle seen from behind (an open mesh
// seen through a hole) gets it turned toward the eye. Either winding.
TEST(SurfacePass, NormalTurnedOverOnlyWhereTheTriangleIsSeenFromBehind) {
  const Camera cam = ortho(32);
  for (bool reversed : {false, true}) {
    // The square turned 70 degrees about y, so it faces the eye (+z) at a grazing angle, with
    // vertex normals 25 degrees further round: they face a little away from the eye, as at a
    // smooth mesh's silhouette, while the triangle faces it.
    SurfaceGeometry g = square();
    const float a = radians(70.0f), an = radians(95.0f);
    for (Vec3& p : g.positions) p = Vec3(p.x * std::cos(a), p.y, -p.x * std::sin(a));
    if (reversed)
      for (auto& t : g.triangles) std::swap(t.y, t.z);
    g.normals.assign(4, Vec3(std::sin(an), 0.0f, std::cos(an)));
    NormalSideShader shader;
    MeshRasterScratch scratch;
    SurfaceLayer layer;
    surface_pass(cam, g, shader, scratch, layer, 64, 1);
    int seen = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x)
        if (layer.color.at(x, y, 3) > 0) {
          ++seen;
          EXPECT_EQ(layer.color.at(x, y, 0), 0.0f) << "turned over at " << x << "," << y;
        }
    EXPECT_GT(seen, 80);
    // The same square seen from behind: every normal is turned toward the eye.
    SurfaceGeometry back = square();
    for (auto& p : back.positions) p.x = -p.x;  // mirrored: the winding reverses
    back.normals.assign(4, Vec3(0, 0, -1));     // facing away: its back is what the eye sees
    SurfaceLayer layer2;
    surface_pass(cam, back, shader, scratch, layer2, 64, 1);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x)
        if (layer2.color.at(x, y, 3) > 0) {
          EXPECT_EQ(layer2.color.at(x, y, 0), 1.0f) << x << "," << y;
        }
  }
}

}  // namespace pelt
