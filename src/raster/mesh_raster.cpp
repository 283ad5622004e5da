#include <pelt/raster/mesh_raster.h>

#include <algorithm>

namespace pelt {

void prepare_mesh_raster(const Camera& cam, const std::vector<Vec3>& positions,
                         const std::vector<glm::uvec3>& tris, bool cull, int tile_size, MeshRasterScratch& s,
                         int apron) {
  s.clip.resize(positions.size());
  s.screen.resize(positions.size());
  parallel_for(positions.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      s.clip[i] = cam.to_clip(positions[i]), s.screen[i] = project_vertex(cam, s.clip[i]);
  });
  // Set up per chunk, then concatenate in chunk order (deterministic).
  constexpr size_t kChunk = 4096;
  const size_t chunks = (tris.size() + kChunk - 1) / kChunk;
  auto& part_tris = s.part_tris;
  auto& part_face = s.part_face;
  part_tris.resize(chunks), part_face.resize(chunks);
  for (size_t c = 0; c < chunks; ++c) part_tris[c].clear(), part_face[c].clear();
  parallel_for(chunks, 1, [&](size_t cb, size_t ce) {
    for (size_t c = cb; c < ce; ++c) {
      for (size_t f = c * kChunk; f < std::min(tris.size(), (c + 1) * kChunk); ++f) {
        const glm::uvec3& t = tris[f];
        const size_t before = part_tris[c].size();
        const Vec4 clip[3] = {s.clip[t.x], s.clip[t.y], s.clip[t.z]};
        const ScreenVertex screen[3] = {s.screen[t.x], s.screen[t.y], s.screen[t.z]};
        setup_triangle(cam, clip, screen, part_tris[c]);
        for (size_t k = before; k < part_tris[c].size(); ++k) {
          if (cull && !part_tris[c][k].front_facing) {
            part_tris[c].resize(before);
            break;
          }
          part_face[c].push_back(uint32_t(f));
        }
      }
    }
  });
  s.tris.clear(), s.face.clear();
  for (size_t c = 0; c < chunks; ++c) {
    s.tris.insert(s.tris.end(), part_tris[c].begin(), part_tris[c].end());
    s.face.insert(s.face.end(), part_face[c].begin(), part_face[c].end());
  }
  s.grid.reset(cam.width, cam.height, tile_size);
  // A triangle reaching `apron` pixels into a tile's right or bottom neighbour is binned to the
  // tile too: its bounds grown by the apron toward the top left.
  s.apron = apron;
  s.grid.bin(s.tris.size(), [&](size_t i) {
    PixelRect b = s.tris[i].bounds;
    b.x0 = std::max(0, b.x0 - apron), b.y0 = std::max(0, b.y0 - apron);
    return b;
  });
}

}  // namespace pelt
