#include <pelt/render/surface_pass.h>

#include <algorithm>
#include <limits>

#include "surface_tile.h"

namespace pelt {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

// The frame lattice's storage, kept from frame to frame: the calling thread's own, or a fresh one
// while that is in use (a pass started on this thread as it waits inside another's tiles).
class LatticeLease {
 public:
  LatticeLease() : kept_(!busy()) {
    if (kept_) busy() = true;
  }
  ~LatticeLease() {
    if (kept_) busy() = false;
  }
  LatticeLease(const LatticeLease&) = delete;
  LatticeLease& operator=(const LatticeLease&) = delete;
  surface_detail::FrameLattice& get() { return kept_ ? kept() : own_; }

 private:
  static bool& busy() {
    thread_local bool b = false;
    return b;
  }
  static surface_detail::FrameLattice& kept() {
    thread_local surface_detail::FrameLattice l;
    return l;
  }
  bool kept_;
  surface_detail::FrameLattice own_;
};
}  // namespace

ShadePoint interpolate(const SurfaceGeometry& g, uint32_t face, float b1, float b2) {
  const glm::uvec3 t = g.triangles[face];
  const float b0 = 1.0f - b1 - b2;
  ShadePoint sp;
  sp.p = b0 * g.positions[t.x] + b1 * g.positions[t.y] + b2 * g.positions[t.z];
  const Vec3 n = b0 * g.normals[t.x] + b1 * g.normals[t.y] + b2 * g.normals[t.z];
  sp.n = normalize_or(n, g.normals[t.x]);
  sp.x_axis = tangent_axis(b0 * g.x_axes[t.x] + b1 * g.x_axes[t.y] + b2 * g.x_axes[t.z], sp.n);
  if (!g.uvs.empty()) sp.uv = b0 * g.uvs[t.x] + b1 * g.uvs[t.y] + b2 * g.uvs[t.z];
  if (!g.bounce.empty()) sp.bounce = b0 * g.bounce[t.x] + b1 * g.bounce[t.y] + b2 * g.bounce[t.z];
  if (!g.horizon_lift.empty())
    sp.horizon_lift = b0 * g.horizon_lift[t.x] + b1 * g.horizon_lift[t.y] + b2 * g.horizon_lift[t.z];
  return sp;
}

void depth_pass(const Camera& cam, const SurfaceGeometry& g, MeshRasterScratch& scratch, DepthImage& depth,
                int tile_size) {
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch);
  depth.reshape(cam.width, cam.height, 1);
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, const PixelRect&, auto&& fragments) {
    // The tile's depths in a small buffer (stays in cache), written out once.
    const int tw = r.x1 - r.x0;
    thread_local std::vector<float> d;
    const size_t n = size_t(tw) * size_t(r.y1 - r.y0);
    d.assign(n + 3, kInf);  // 3 spare: a group's lanes past the last pixel (stored back unchanged)
    float far = -1.0f;      // the tile's farthest depth once the front faces are in
    fragments(
        [&](uint32_t, int x, int y, I4 mask, F4 z, F4, F4) {
          float* o = d.data() + size_t(y - r.y0) * tw + size_t(x - r.x0);
          const F4 cur = load4(o);
          store4(o, ((z < cur) & mask) ? z : cur);
        },
        [&](const ScreenTriangle& t) {
          if (far < 0) far = tile_far_depth(d.data(), n);
          return nearest_depth(t) > far;
        });
    for (int y = r.y0; y < r.y1; ++y) std::copy_n(d.data() + size_t(y - r.y0) * tw, tw, depth.pixel(r.x0, y));
  });
}

void surface_pass(const Camera& cam, const SurfaceGeometry& g, const SurfaceShader& shader,
                  MeshRasterScratch& scratch, SurfaceLayer& out, int tile_size, int shading_rate,
                  bool write_depth) {
  using namespace surface_detail;
  // Blocks (rate 2) and lattice cells (rates 4 and 8) are aligned to multiples of their size in
  // the image, so the image does not depend on the tile size; a cell's far corners lie one pixel
  // into the next tiles, which each tile therefore also draws (an apron of 1).
  const int step = shading_rate >= 8 ? 8 : shading_rate >= 4 ? 4 : shading_rate >= 2 ? 2 : 1;
  tile_size = (tile_size + step - 1) / step * step;
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch, step >= 4 ? 1 : 0);
  out.color.reshape(cam.width, cam.height, 4);
  if (write_depth)
    out.depth.reshape(cam.width, cam.height, 1);
  else
    out.depth = DepthImage();
  LatticeLease lease;
  surface_detail::FrameLattice& lattice = lease.get();
  if (step >= 4) lattice.start(cam.width, cam.height);
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, const PixelRect& dr, auto&& fragments) {
    Visibility vis(dr);
    const bool drew = vis.draw(fragments);
    const int tw = r.x1 - r.x0;
    if (write_depth)
      for (int y = r.y0; y < r.y1; ++y) std::copy_n(vis.depth_row(r.x0, y), tw, out.depth.pixel(r.x0, y));
    if (!drew) {  // background only
      for (int y = r.y0; y < r.y1; ++y) std::fill(out.color.pixel(r.x0, y), out.color.pixel(r.x1, y), 0.0f);
      return;
    }
    SurfaceTileShading(cam, g, shader, scratch, vis, r, dr, out.color, &lattice).shade(step);
  });
}

}  // namespace pelt
