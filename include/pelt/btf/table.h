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

}  // namespace pelt
