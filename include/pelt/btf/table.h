#pragma once
// A picture of a whole BTF: one cell per (view, light) pair — views down, lights across, both in
// table order (elevation rings, then azimuth) — each cell showing the K x K texels (v up). Thin
// dark lines separate the elevation rings. For docs and for looking at what a file holds.

#include <pelt/btf/btf.h>
#include <pelt/core/image.h>

namespace pelt {

// `cell` pixels a side per (view, light) pair (each texel gets cell / K pixels, at least 1);
// values are multiplied by `exposure`, or by 1 / (99th percentile) when exposure is 0.
Image btf_table_image(const LowPassBtf& btf, int cell, float exposure);

// The interpolated BTF over the whole light hemisphere for one view and uv: a `size` x `size`
// picture of the disc in the equal-angle projection of hemisphere.h (centre = the normal, rim =
// the horizon, +x = the tilt direction to the right, +y up), so the interpolation, the anisotropy
// and the fade towards the horizon can be seen. Outside the disc: dark gray. When `marks`, the
// light sample directions are dotted. Values times `exposure` (0: 1 / the brightest value).
Image btf_light_disc_image(const LowPassBtf& btf, const Vec3& view_local, Vec2 uv, int size, float exposure,
                           bool marks);

}  // namespace pelt
