#include <pelt/render/surface_pass.h>

#include <limits>

namespace pelt {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

ShadePoint interpolate(const SurfaceGeometry& g, uint32_t face, float b1, float b2) {
  const glm::uvec3 t = g.triangles[face];
  const float b0 = 1.0f - b1 - b2;
  ShadePoint sp;
  sp.p = b0 * g.positions[t.x] + b1 * g.positions[t.y] + b2 * g.positions[t.z];
  const Vec3 n = b0 * g.normals[t.x] + b1 * g.normals[t.y] + b2 * g.normals[t.z];
  sp.n = normalize_or(n, g.normals[t.x]);
  const Vec3 x = b0 * g.x_axes[t.x] + b1 * g.x_axes[t.y] + b2 * g.x_axes[t.z];
  Vec3 xp = x - glm::dot(x, sp.n) * sp.n;
  if (glm::dot(xp, xp) < 1e-12f) {
    Vec3 b;
    orthonormal_basis(sp.n, xp, b);
  }
  sp.x_axis = glm::normalize(xp);
  if (!g.uvs.empty()) sp.uv = b0 * g.uvs[t.x] + b1 * g.uvs[t.y] + b2 * g.uvs[t.z];
  return sp;
}

void depth_pass(const Camera& cam, const SurfaceGeometry& g, MeshRasterScratch& scratch, DepthImage& depth,
                int tile_size) {
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch);
  depth = Image(cam.width, cam.height, 1, kInf);
  for_each_mesh_tile(cam, scratch, [&](const PixelRect&, auto&& fragments) {
    fragments([&](uint32_t, int x, int y, float z, float, float) {
      float& d = depth.at(x, y, 0);
      if (z < d) d = z;
    });
  });
}

void surface_pass(const Camera& cam, const SurfaceGeometry& g, const SurfaceShader& shader,
                  MeshRasterScratch& scratch, SurfaceLayer& out, int tile_size) {
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch);
  out.color = Image(cam.width, cam.height, 4, 0.0f);
  out.depth = Image(cam.width, cam.height, 1, kInf);
  struct Hit {
    uint32_t face;
    float b1, b2;
  };
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, auto&& fragments) {
    const int tw = r.x1 - r.x0;
    std::vector<Hit> hits(size_t(tw) * size_t(r.y1 - r.y0), Hit{~0u, 0, 0});
    // Nearest fragment per pixel; ties go to the lower face index, so the result is order-free.
    fragments([&](uint32_t f, int x, int y, float z, float b1, float b2) {
      float& d = out.depth.at(x, y, 0);
      Hit& h = hits[size_t(y - r.y0) * tw + (x - r.x0)];
      if (z < d || (z == d && f < h.face)) {
        d = z;
        h = Hit{f, b1, b2};
      }
    });
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) {
        const Hit& h = hits[size_t(y - r.y0) * tw + (x - r.x0)];
        if (h.face == ~0u) continue;
        ShadePoint sp = interpolate(g, h.face, h.b1, h.b2);
        const Vec3 v = cam.view_vector(sp.p);
        if (glm::dot(sp.n, v) < 0) sp.n = -sp.n;  // a back face seen through a hole
        const Vec3 c = shader.shade(sp, v);
        float* o = out.color.pixel(x, y);
        o[0] = c.x, o[1] = c.y, o[2] = c.z, o[3] = 1.0f;
      }
    }
  });
}

}  // namespace pelt
