#include <pelt/render/surface_pass.h>

#include <algorithm>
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
                  MeshRasterScratch& scratch, SurfaceLayer& out, int tile_size, int shading_rate) {
  if (tile_size % 2) ++tile_size;  // keep 2x2 blocks aligned to even pixels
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
    auto shade_at = [&](uint32_t face, float b1, float b2) {
      ShadePoint sp = interpolate(g, face, b1, b2);
      const Vec3 v = cam.view_vector(sp.p);
      if (glm::dot(sp.n, v) < 0) sp.n = -sp.n;  // a back face seen through a hole
      return shader.shade(sp, v);
    };
    auto put = [&](int x, int y, const Vec3& c) {
      float* o = out.color.pixel(x, y);
      o[0] = c.x, o[1] = c.y, o[2] = c.z, o[3] = 1.0f;
    };
    auto hit = [&](int x, int y) -> const Hit& { return hits[size_t(y - r.y0) * tw + (x - r.x0)]; };
    const int step = shading_rate >= 2 ? 2 : 1;
    for (int y = r.y0; y < r.y1; y += step) {
      for (int x = r.x0; x < r.x1; x += step) {
        if (step == 2 && x + 1 < r.x1 && y + 1 < r.y1) {
          const Hit &a = hit(x, y), &b = hit(x + 1, y), &c = hit(x, y + 1), &d = hit(x + 1, y + 1);
          if (a.face != ~0u && a.face == b.face && a.face == c.face && a.face == d.face) {
            const Vec3 col =
                shade_at(a.face, 0.25f * (a.b1 + b.b1 + c.b1 + d.b1), 0.25f * (a.b2 + b.b2 + c.b2 + d.b2));
            put(x, y, col), put(x + 1, y, col), put(x, y + 1, col), put(x + 1, y + 1, col);
            continue;
          }
        }
        for (int yy = y; yy < std::min(y + step, r.y1); ++yy)
          for (int xx = x; xx < std::min(x + step, r.x1); ++xx) {
            const Hit& h = hit(xx, yy);
            if (h.face != ~0u) put(xx, yy, shade_at(h.face, h.b1, h.b2));
          }
      }
    }
  });
}

}  // namespace pelt
