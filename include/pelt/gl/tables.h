#pragma once
// CPU-side data the GL shaders read, packed into flat arrays for storage buffers.

#include <pelt/btf/btf.h>
#include <pelt/btf/hemisphere.h>

#include <cstdint>
#include <vector>

namespace pelt::gl {

// A HemisphereInterpolator as the uint array shading.glsl's hemi_weights_at() walks (floats
// stored by their bits): the interpolator's own triangles, grid and boundary (btf/hemisphere.h),
// so the same barycentric test and the same nearest-edge clamp give the CPU's weights. Layout, all
// offsets relative to the table's start:
//   [0] points  [1] triangles  [2] boundary edges  [3] grid cells per side G  [4] grid half-width
//   [5] triangle records  [6] cell starts (G*G + 1)  [7] cell triangle lists  [8] edges  [9] points
//   [10] cell edge starts (G*G + 1)  [11] cell edge lists
// A triangle record is 9 words: origin (x, y), the barycentric matrix m00 m01 m10 m11 ((b1, b2) =
// m (p - origin)), then the three sample indices.
std::vector<uint32_t> hemisphere_table(const HemisphereInterpolator& h);

// A BTF's view and light tables in one array (the storage buffer), with where each starts and
// their 12-word headers (the shaders take those as uniforms).
struct BtfTables {
  std::vector<uint32_t> words;
  uint32_t base[2] = {0, 0};
  uint32_t header[24] = {};
};
BtfTables btf_tables(const LowPassBtf& btf);

}  // namespace pelt::gl
