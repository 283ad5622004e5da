#pragma once
// Two material units compared view by view (`pelt unit compare`): how alike their mattes, the
// gray's dependence on the view, its contrast and its run from root to tip are. For checking a
// synthetic unit (`pelt unit synth`) against one acquired from strands (`pelt acquire`) under the
// same light: the pattern layer's own fidelity, apart from any scene.

#include <pelt/material/material_unit.h>

#include <string>
#include <vector>

namespace pelt {

// Rows of the gray's profile along the strands (root to tip).
inline constexpr int kUnitProfileBands = 8;

// One view of A against B's view in the same direction. B is sampled on A's texel grid (the same
// texture coordinates: both images frame the unit's projection, the tilt axis up the image).
struct UnitViewComparison {
  int view_a = 0, view_b = 0;
  float theta_deg = 0, phi_deg = 0;
  // Intersection over union of the texels with alpha >= 0.5.
  double matte_iou = 0;
  // Σ alpha of A over Σ alpha of B (the coverage of the view).
  double coverage_ratio = 0;
  // The view's alpha-weighted mean gray over the unit's (the mean over all its views), A's over
  // B's: how the gray depends on the view direction, whatever each unit's overall scale.
  double view_gray_ratio = 0;
  // Alpha-weighted coefficient of variation of the gray over the covered texels (sd / mean).
  double contrast_a = 0, contrast_b = 0;
  // The alpha-weighted mean gray in kUnitProfileBands bands of v (root to tip), over the view's
  // mean; profile_l1 is the mean |A - B| over the bands both cover.
  std::vector<double> profile_a, profile_b;
  double profile_l1 = 0;
};

struct UnitComparison {
  std::vector<UnitViewComparison> views;
  // Over the views: mean matte IoU, mean |log view_gray_ratio|, mean |log((contrast_a + 0.01) /
  // (contrast_b + 0.01))| (a flat gray against a textured one is far, not undefined), mean
  // profile_l1.
  double matte_iou = 0, view_gray_log = 0, contrast_log = 0, profile_l1 = 0;
};

// Every view of `a` against the view of `b` with the same direction (within half a degree).
// Throws InputError naming `b_name` and the view when `b` has no view there.
UnitComparison compare_units(const MaterialUnit& a, const MaterialUnit& b,
                             const std::string& b_name = "unit B");

}  // namespace pelt
