#include <pelt/render/composite.h>
#include <pelt/render/shaders.h>
#include <pelt/render/surface_pass.h>

#include <gtest/gtest.h>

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
  CameraDesc d;
  d.projection = Projection::Orthographic;
  d.eye = Vec3(0, 0, 3), d.target = Vec3(0);
  d.ortho_height = 2.0f;
  Bounds b;
  b.extend(Vec3(-1)), b.extend(Vec3(1));
  return make_camera(d, b, n, n);
}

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
