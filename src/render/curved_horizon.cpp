#include <pelt/render/curved_horizon.h>

#include <pelt/core/error.h>

namespace pelt {

std::vector<float> convex_curvature(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                    const std::vector<glm::uvec3>& triangles) {
  const size_t V = positions.size();
  PELT_CHECK(normals.size() == V) << normals.size() << " normals for " << V << " vertices";
  std::vector<float> sum(V, 0.0f), count(V, 0.0f);
  auto edge = [&](uint32_t i, uint32_t j) {
    const Vec3 d = positions[i] - positions[j];
    const float d2 = glm::dot(d, d);
    if (!(d2 > 1e-20f)) return;
    const float k = std::max(0.0f, glm::dot(normals[i] - normals[j], d) / d2);
    sum[i] += k, sum[j] += k, count[i] += 1, count[j] += 1;
  };
  for (const glm::uvec3& t : triangles) edge(t.x, t.y), edge(t.y, t.z), edge(t.z, t.x);
  std::vector<float> k(V, 0.0f);
  for (size_t i = 0; i < V; ++i) k[i] = count[i] > 0 ? sum[i] / count[i] : 0.0f;
  // One pass of neighbour averaging (each vertex with the vertices it shares an edge with).
  std::vector<float> s(k), c(V, 1.0f);
  for (const glm::uvec3& t : triangles) {
    const uint32_t v[3] = {t.x, t.y, t.z};
    for (int a = 0; a < 3; ++a) {
      const uint32_t i = v[a], j = v[(a + 1) % 3];
      s[i] += k[j], s[j] += k[i], c[i] += 1, c[j] += 1;
    }
  }
  for (size_t i = 0; i < V; ++i) k[i] = s[i] / c[i];
  return k;
}

}  // namespace pelt
