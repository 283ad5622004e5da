#pragma once
// Rasterizing a triangle mesh in tiles: vertices to clip space once, triangles clipped and set
// up in parallel, binned, and each tile's fragments handed to a callback on one thread.
// Used by the depth prepass and the BTF pass.

#include <pelt/core/parallel.h>
#include <pelt/raster/camera.h>
#include <pelt/raster/rasterizer.h>
#include <pelt/raster/tiles.h>

#include <vector>

namespace pelt {

struct MeshRasterScratch {
  std::vector<Vec4> clip;
  std::vector<ScreenTriangle> tris;
  std::vector<uint32_t> face;
  TileGrid grid;
};

// Sets up and bins the mesh for `cam`. `cull` drops back faces (counter-clockwise = front).
void prepare_mesh_raster(const Camera& cam, const std::vector<Vec3>& positions,
                         const std::vector<glm::uvec3>& tris, bool cull, int tile_size, MeshRasterScratch& s);

// Calls tile_fn(rect, for_each_fragment) per tile in parallel, where for_each_fragment(frag) calls
// frag(tri, x, y, z, l1, l2) for every fragment of the tile's triangles: `tri` indexes s.tris
// (s.face[tri] is its mesh face) and (l1, l2) are screen-space weights, turned into the face's
// barycentrics by perspective_barycentrics(s.tris[tri], l1, l2, ...) for the fragments kept.
template <class TileFn>
void for_each_mesh_tile(const Camera& cam, const MeshRasterScratch& s, TileFn&& tile_fn) {
  (void)cam;
  parallel_for(size_t(s.grid.tile_count()), 1, [&](size_t b, size_t e) {
    for (size_t tile = b; tile < e; ++tile) {
      const PixelRect r = s.grid.tile_rect(int(tile));
      auto fragments = [&](auto&& frag) {
        for (const uint32_t* it = s.grid.begin(int(tile)); it != s.grid.end(int(tile)); ++it) {
          const uint32_t ti = *it;
          rasterize_screen(s.tris[ti], r,
                           [&](int x, int y, float z, float l1, float l2) { frag(ti, x, y, z, l1, l2); });
        }
      };
      tile_fn(r, fragments);
    }
  });
}

}  // namespace pelt
