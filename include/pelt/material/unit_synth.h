#pragma once
// Synthetic material units (paper §4.1: sample images "rendered synthetically"): the strand model
// of strands.h rendered from each requested view, anti-aliased, coverage as alpha, shaded as
// fibres (the fibre model of strands.h, Lambert by default) with self-shadowing, turned to gray.
//
// Framing: the same scale for every view (so micropolygons of constant apparent size show the
// unit at constant size, material_unit.h); the root sits on the image's vertical centre line
// (u = 0.5) and each view's window is centred vertically on the unit's projection, so the
// recorded root v varies with the view (near the bottom from the side, near the middle when
// seen along the strands). Isotropic units are rendered from φ = 90° (from the side of the plane
// in which a fur lock bends, so the bend shows). Lighting, in the tilt frame: a key light from
// the surface-normal side and a little towards the tips, a weaker light from the eye, and some
// ambient; the gray is then scaled once for the whole unit so that its mean over the covered
// pixels of all views is 0.6.

#include <pelt/material/material_unit.h>
#include <pelt/strands/strands.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pelt {

struct UnitSynthOptions {
  StrandPreset preset = StrandPreset::Fur;
  std::vector<float> thetas_deg{160, 130, 90, 40, 10};  // the paper's five angles (§5)
  std::vector<float>
      phis_deg;    // empty: isotropic; else anisotropic, every θ with every φ (once at θ = 0, 180)
  int size = 128;  // image height, pixels; the width follows the unit's shape
  uint64_t seed = 1;
  int supersampling = 3;
  std::string name;  // empty: the preset's name
  // How a fibre scatters (strands.h). Chiang et al.'s fibre with its calibrated fill is the
  // closer to a Cycles acquisition of the same strands under the same lights (pelt unit compare,
  // docs/units.md, "Comparing units").
  FibreModel fibre = FibreModel::Chiang;
  // The light each fibre gets unshadowed, as a share of each light (times its albedo): the
  // diffuse multiple scattering the tuft's shadow maps stop. Negative: the fibre's calibrated
  // share (default_fill).
  float fill = -1.0f;
};

// The fill calibrated for a fibre model against Cycles acquisitions of the three presets lit as
// unit synth lights them (`pelt acquire --unit-light key`; docs/units.md): 0.03 for Chiang's
// fibre, whose lobes already carry the forward and multiple scattering within a fibre, and the
// 0.25 the Kajiya-Kay and Lambert fibres were always given.
float default_fill(FibreModel fibre);

// Throws UsageError for bad options (no angles, angles out of range, duplicate views, size out of
// [8, 4096]).
MaterialUnit synth_unit(const UnitSynthOptions& options);

}  // namespace pelt
