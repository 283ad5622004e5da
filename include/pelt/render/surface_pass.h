#pragma once
// The surface pass: the mesh rasterized with a z-buffer and shaded once per visible pixel
// (deferred: the nearest triangle and its barycentrics are kept per pixel, then shaded). With a
// BTF shader this is the paper's BTF rendering (§3, §4.5, figure 6); without one, a Lambert
// shading of the bare mesh. Also gives the depth prepass for the pattern pass.

#include <pelt/core/image.h>
#include <pelt/raster/camera.h>
#include <pelt/raster/mesh_raster.h>

#include <cstdint>
#include <vector>

namespace pelt {

// What a shader needs at a surface point. x_axis is the tilt direction projected onto the
// tangent plane (the BTF frame's first axis, docs/design.md "Frames"), unit and perpendicular to n.
struct ShadePoint {
  Vec3 p, n, x_axis;
  Vec2 uv{0};
  Vec3 bounce{0};          // light bounced off the body onto p (render/bounce.h; 0 without)
  float horizon_lift = 0;  // Δ of render/curved_horizon.h, radians (0: the flat BTF's horizon)
};

// Outgoing linear RGB at a surface point toward the eye (v: unit, from p to the eye).
class SurfaceShader {
 public:
  virtual ~SurfaceShader() = default;
  virtual Vec3 shade(const ShadePoint& sp, const Vec3& v) const = 0;
  // shade() that also tells how the lights' shadow maps see sp: bit i set when light i's map
  // lights it fully, bit 16 + i when only partly (in a penumbra); 0 for a shader without shadows.
  // The lattice shading interpolates only across cells whose corners agree and are not partial.
  virtual Vec3 shade_tracked(const ShadePoint& sp, const Vec3& v, uint32_t& shadow_state) const {
    shadow_state = 0;
    return shade(sp, v);
  }
};

// The shadow_state bits of one light's visibility (SurfaceShader::shade_tracked).
inline uint32_t shadow_state_bits(int light, float visibility) {
  if (light >= 16) return 0;
  return visibility >= 1.0f ? 1u << light : visibility > 0.0f ? 1u << (16 + light) : 0u;
}

// A mesh prepared for the surface pass: per-vertex attributes in the layout the pass reads.
struct SurfaceGeometry {
  std::vector<Vec3> positions;      // possibly pushed out along the normals (offset surface)
  std::vector<Vec3> normals;        // unit
  std::vector<Vec3> x_axes;         // unit, perpendicular to the normals
  std::vector<Vec2> uvs;            // empty when the mesh has none
  std::vector<Vec3> bounce;         // render/bounce.h's b per vertex; empty: none
  std::vector<float> horizon_lift;  // render/curved_horizon.h's Δ per vertex; empty: none
  std::vector<glm::uvec3> triangles;
};

struct SurfaceLayer {
  Image color;       // RGBA, alpha 1 where the surface is seen
  DepthImage depth;  // 1 channel, +inf where empty
};

// Per-pixel nearest surface: depth only (the depth prepass). Two-sided.
void depth_pass(const Camera& cam, const SurfaceGeometry& g, MeshRasterScratch& scratch, DepthImage& depth,
                int tile_size = 64);

// The shaded surface. Two-sided (back faces shaded with the flipped normal). `shading_rate` 1
// shades every pixel. With 2, a 2x2 block of pixels that all see the same triangle is shaded
// once, at the block's mean barycentrics, and one whose four points lie on one smooth piece of
// surface (see surface_pass.cpp) once at their mean (the BTF is low-pass filtered, so its shading
// varies slowly); other blocks per pixel. With 4, the pixels at multiples of 4 in x and y are
// shaded exactly and each 4x4 cell between them whose corners and pixels lie on one smooth piece
// of surface is interpolated bilinearly from its corners; other cells as with 2. With 8, the
// same on an 8-pixel lattice, cells that fail splitting into 4x4 ones. Blocks and cells are
// aligned in the image, so the image does not depend on the tile size. Without `write_depth`,
// out.depth is left empty (for callers with a depth prepass of their own).
void surface_pass(const Camera& cam, const SurfaceGeometry& g, const SurfaceShader& shader,
                  MeshRasterScratch& scratch, SurfaceLayer& out, int tile_size = 64, int shading_rate = 1,
                  bool write_depth = true);

// The shading inputs at barycentric (b1, b2) of triangle `face`.
ShadePoint interpolate(const SurfaceGeometry& g, uint32_t face, float b1, float b2);

}  // namespace pelt
