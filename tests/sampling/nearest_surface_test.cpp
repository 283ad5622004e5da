// The nearest-triangle query (sampling/nearest_surface.h) against a brute-force search.
#include <pelt/core/rng.h>
#include <pelt/geometry/mesh.h>
#include <pelt/sampling/nearest_surface.h>

#include <gtest/gtest.h>

#include "testing.h"

using namespace pelt;

TEST(NearestSurface, ClosestOnTriangleRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Vec3 bary;
  EXPECT_EQ(closest_on_triangle(Vec3(0.2f, 0.3f, 5), a, b, c, bary), Vec3(0.2f, 0.3f, 0));  // the face
  EXPECT_NEAR(bary.x, 0.5f, 1e-6f);
  EXPECT_EQ(closest_on_triangle(Vec3(-1, -1, 0), a, b, c, bary), a);  // a vertex
  EXPECT_EQ(bary, Vec3(1, 0, 0));
  const Vec3 e = closest_on_triangle(Vec3(1, 1, 0), a, b, c, bary);  // the hypotenuse
  EXPECT_NEAR(e.x, 0.5f, 1e-6f);
  EXPECT_NEAR(e.y, 0.5f, 1e-6f);
  EXPECT_NEAR(bary.y + bary.z, 1.0f, 1e-6f);
}

TEST(NearestSurface, MatchesBruteForceOnTheBunny) {
  const Mesh mesh = load_mesh(pelt::testing::data_dir() / "meshes/bunny.obj");
  const NearestTriangle nearest(mesh, 0, uint32_t(mesh.triangles.size()));
  const Bounds b = mesh.bounds();
  Rng rng(7);
  for (int q = 0; q < 300; ++q) {
    // Inside the bounds and up to half the model's length outside them.
    const Vec3 u(rng.uniform(), rng.uniform(), rng.uniform());
    const Vec3 p = b.min - 0.5f * b.extent() + u * 2.0f * b.extent();
    float best = 1e30f;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      Vec3 bary;
      const glm::uvec3 tr = mesh.triangles[t];
      best = std::min(best, glm::length(closest_on_triangle(p, mesh.positions[tr[0]], mesh.positions[tr[1]],
                                                            mesh.positions[tr[2]], bary) -
                                        p));
    }
    const NearestTriangle::Hit hit = nearest.find(p);
    ASSERT_NEAR(hit.distance, best, 1e-6f * b.length()) << q;
    const glm::uvec3 tr = mesh.triangles[hit.triangle];
    const Vec3 from_bary = hit.bary.x * mesh.positions[tr[0]] + hit.bary.y * mesh.positions[tr[1]] +
                           hit.bary.z * mesh.positions[tr[2]];
    EXPECT_NEAR(glm::length(from_bary - hit.point), 0.0f, 1e-5f * b.length());
    // With a limit below the distance nothing is found (or something within the limit).
    const NearestTriangle::Hit limited = nearest.find(p, 0.5f * best);
    EXPECT_TRUE(!(limited.distance <= 0.5f * best)) << q;
  }
}
