#pragma once
// Rasterizing a triangle mesh in tiles: vertices to clip space once, triangles clipped and set
// up in parallel, binned, and each tile's fragments handed to a callback on one thread.
// Used by the depth prepass and the BTF pass.

#include <pelt/core/parallel.h>
#include <pelt/raster/camera.h>
#include <pelt/raster/rasterizer.h>
#include <pelt/raster/tiles.h>

#include <limits>
#include <vector>

namespace pelt {

struct MeshRasterScratch {
  std::vector<Vec4> clip;            // per vertex
  std::vector<ScreenVertex> screen;  // per vertex, projected once
  std::vector<ScreenTriangle> tris;
  std::vector<uint32_t> face;
  TileGrid grid;
  int apron = 0;  // pixels each tile also draws beyond its right and bottom edges
  // Per chunk of faces, set up in parallel (kept from frame to frame, like the rest).
  std::vector<std::vector<ScreenTriangle>> part_tris;
  std::vector<std::vector<uint32_t>> part_face;
};

// Sets up and bins the mesh for `cam`. `cull` drops back faces (counter-clockwise = front). With an
// `apron` of n pixels, every tile also draws the n columns and rows past its right and bottom
// edges (its neighbours' first pixels), for passes that read a little beyond the tile.
void prepare_mesh_raster(const Camera& cam, const std::vector<Vec3>& positions,
                         const std::vector<glm::uvec3>& tris, bool cull, int tile_size, MeshRasterScratch& s,
                         int apron = 0);

// Calls tile_fn(tile, drawn, for_each_fragment) per tile in parallel: `tile` is the tile's pixel
// rectangle, `drawn` the same grown by the apron at its right and bottom (within the image), where
// the fragments are. for_each_fragment(frag4, skip_back) calls frag4(tri, x, y, mask, z, l1, l2) for the
// fragments of the tile's triangles, four pixels at a time (x .. x + 3 of row y in vector lanes, those set
// in `mask` covered, see rasterize_screen4): `tri` indexes s.tris (s.face[tri] is its mesh face) and (l1, l2)
// are screen-space weights, turned into the face's barycentrics by perspective_barycentrics(s.tris[tri], l1,
// l2, ...) for the fragments kept. Front-facing triangles come first; then each back-facing one is drawn
// unless skip_back(triangle) says every fragment of it would be rejected (a pass that keeps the nearest
// fragment: when the triangle's nearest depth lies behind the farthest depth the front faces left in `drawn`
// — on a closed part of a mesh every back face is).
template <class TileFn>
void for_each_mesh_tile(const Camera& cam, const MeshRasterScratch& s, TileFn&& tile_fn) {
  parallel_for(size_t(s.grid.tile_count()), 1, [&](size_t b, size_t e) {
    for (size_t tile = b; tile < e; ++tile) {
      const PixelRect r = s.grid.tile_rect(int(tile));
      const PixelRect d{r.x0, r.y0, std::min(cam.width, r.x1 + s.apron),
                        std::min(cam.height, r.y1 + s.apron)};
      auto fragments = [&](auto&& frag4, auto&& skip_back) {
        for (int pass = 0; pass < 2; ++pass) {
          for (const uint32_t* it = s.grid.begin(int(tile)); it != s.grid.end(int(tile)); ++it) {
            const uint32_t ti = *it;
            const ScreenTriangle& t = s.tris[ti];
            if (t.front_facing != (pass == 0) || (pass == 1 && skip_back(t))) continue;
            rasterize_screen4(
                t, d, [&](int x, int y, I4 mask, F4 z, F4 l1, F4 l2) { frag4(ti, x, y, mask, z, l1, l2); });
          }
        }
      };
      tile_fn(r, d, fragments);
    }
  });
}

// The tile's farthest depth in `depth` (tw x th, row-major), +inf when a pixel is still empty:
// a triangle whose nearest depth is beyond it cannot be the nearest fragment anywhere in the tile.
inline float tile_far_depth(const float* depth, size_t n) {
  // Sixteen depths at a time in four lanes of std::max (NaN skipped as there), stopping at the
  // first +inf, which nothing exceeds; the lanes' largest is the loop's (the order of a max
  // changes at most the sign of a zero, which no depth comparison sees).
  constexpr float kInf = std::numeric_limits<float>::infinity();
  F4 m4 = {0, 0, 0, 0};
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    for (int k = 0; k < 16; k += 4) {
      const F4 d = load4(depth + i + k);
      m4 = m4 < d ? d : m4;
    }
    if (lane_bits(m4 == kInf) != 0) return kInf;
  }
  float m = 0.0f;
  for (int k = 0; k < 4; ++k) m = std::max(m, m4[k]);
  for (; i < n; ++i) m = std::max(m, depth[i]);
  return m;
}
inline float nearest_depth(const ScreenTriangle& t) {
  return std::min(std::min(t.z[0], t.z[1]), t.z[2]);
}

}  // namespace pelt
