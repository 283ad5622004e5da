#pragma once
// The nearest point of a mesh to a query point (a groom's strand roots projected onto the body):
// exact closest points on triangles (Ericson, "Real-Time Collision Detection", 5.1.5), found
// through a uniform grid of the triangles' boxes searched in growing shells around the query's
// cell, stopping once no unsearched cell can hold anything nearer (or anything within the
// caller's distance limit).

#include <pelt/core/math.h>
#include <pelt/geometry/mesh.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace pelt {

// The closest point to `q` on triangle (a, b, c), with its barycentric weights (summing to 1).
Vec3 closest_on_triangle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary);

class NearestTriangle {
 public:
  // Over triangles [first, first + count) of `mesh` (which must outlive this).
  NearestTriangle(const Mesh& mesh, uint32_t first, uint32_t count);

  struct Hit {
    uint32_t triangle = 0;  // index into mesh.triangles
    Vec3 point{0}, bary{1, 0, 0};
    float distance = std::numeric_limits<float>::infinity();  // infinity: nothing within the limit
  };
  // The nearest point of the triangles to q; triangles farther than `limit` may be skipped (the
  // hit then has distance infinity when none is nearer).
  Hit find(const Vec3& q, float limit = std::numeric_limits<float>::infinity()) const;

 private:
  IVec2 span(int axis, float lo, float hi) const;
  const Mesh& mesh_;
  Vec3 origin_{0};
  float cell_ = 1;
  glm::ivec3 dims_{1};
  std::vector<uint32_t> start_;  // per cell, into tris_ (CSR)
  std::vector<uint32_t> tris_;
};

}  // namespace pelt
