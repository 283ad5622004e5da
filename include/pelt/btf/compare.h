#pragma once
// How close one BTF is to another (`pelt btf compare A B`): over the (view, light) direction
// pairs both tables sample, the luminance of A against B — the geometric mean of the ratio
// A / B and the mean |log(A / B)| — overall and binned by the light's elevation, the view's
// elevation and the azimuth between them. Made to hold a synthetic BTF against an acquired one
// (docs/btf.md, "The fibre model").
//
// Values: the Rec. 709 luminance of a pair's mean over its K x K texels (so tables of different
// K compare by their low-pass mean). A pair where both values lie below `floor` is skipped (both
// dark: they agree, and their ratio is noise); where one does, it is raised to `floor` (so a
// black value against a lit one counts, finitely). Directions match when their θ and φ agree
// within 0.01° (φ modulo 360°; any φ at θ = 0).
#include <pelt/btf/btf.h>

#include <string>
#include <vector>

namespace pelt {

struct BtfCompareBin {
  std::string label;
  size_t pairs = 0;
  double log_sum = 0.0, abs_log_sum = 0.0;  // of log(A / B)
  double a_sum = 0.0, b_sum = 0.0;          // luminance
  double ratio() const;                     // exp(mean log(A / B)); NaN without pairs
  double mean_abs_log() const;              // mean |log(A / B)|; NaN without pairs
  double mean_a() const;
  double mean_b() const;
  void add(double a, double b);
};

struct BtfComparison {
  size_t common_views = 0, common_lights = 0;
  size_t skipped = 0;  // pairs where both lay below the floor
  size_t clamped = 0;  // pairs where one was raised to the floor
  float floor = 0.0f;
  BtfCompareBin overall;
  std::vector<BtfCompareBin> by_light_theta;  // one per light elevation, ascending
  std::vector<BtfCompareBin> by_view_theta;   // one per view elevation, ascending
  // |φ_light − φ_view| folded into [0°, 180°]: "normal" (either at θ = 0: no azimuth), then
  // [0, 45), [45, 90), [90, 135), [135, 180]; 0 is the light on the eye's side.
  std::vector<BtfCompareBin> by_azimuth;
};

// A against B over the pairs both hold (none: overall.pairs == 0). floor > 0.
BtfComparison compare_btfs(const LowPassBtf& a, const LowPassBtf& b, float floor = 1e-3f);

}  // namespace pelt
