#pragma once
// A quick look at sampling points (`pelt sample --preview`): an orthographic view of the mesh,
// shaded gray, with each front-facing point splatted as a dark dot and, optionally, its tilt drawn
// as a short segment. Depth-tested against the mesh, so hidden points do not show. This is a
// diagnostic picture, not the renderer.

#include <pelt/core/image.h>
#include <pelt/geometry/mesh.h>
#include <pelt/sampling/surface_points.h>

namespace pelt {

struct PointPreviewDesc {
  int width = 512, height = 512;
  float azimuth_deg = 0.0f;     // view from this direction around +y, from +z toward +x
  float elevation_deg = 10.0f;  // above the horizontal plane
  float zoom = 1.0f;            // 1 = the whole mesh fits; 2 = twice as large (about the centre)
  float dot_radius = 1.2f;      // pixels
  float tilt_length = 0.0f;     // segment length as a fraction of the model's length; 0 = no segments
};

// RGB image of `points` on `mesh` as seen per `desc`.
Image render_point_preview(const Mesh& mesh, const SurfacePoints& points, const PointPreviewDesc& desc);

// `a` and `b` side by side (same height), separated by `gap` white columns.
Image side_by_side(const Image& a, const Image& b, int gap = 8);

}  // namespace pelt
