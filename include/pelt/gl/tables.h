#pragma once
// CPU-side data the GL shaders read, packed into flat arrays for storage buffers.

#include <pelt/btf/hemisphere.h>

#include <cstdint>
#include <vector>

namespace pelt::gl {

// A HemisphereInterpolator as the uint array shading.glsl's hemi_weights_at() walks (floats
// stored by their bits). Layout, all offsets relative to the table's start:
//   [0] points  [1] triangles  [2] boundary edges  [3] grid cells per side G  [4] grid half-width
//   [5] triangle records  [6] cell starts (G*G + 1)  [7] cell triangle lists  [8] edges  [9] points
// A triangle record is 9 words: origin (x, y), the barycentric matrix m00 m01 m10 m11 (as
// HemisphereInterpolator keeps it: (b1, b2) = m (p - origin)), then the three sample indices.
// The boundary edges are the triangulation's edges used by one triangle only (its hull), or the
// sorted polyline when the samples are collinear. The same triangles (the interpolator's own),
// the same barycentric test and the same nearest-edge clamp give the CPU's weights.
std::vector<uint32_t> hemisphere_table(const HemisphereInterpolator& h);

}  // namespace pelt::gl
