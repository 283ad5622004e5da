#pragma once
// Synthesis of a low-pass-filtered BTF (§3, §4.5) from the procedural strand model that also
// makes the synthetic material units (material/strands.h), so the BTF and the units show the
// same material.
//
// A tileable patch of the preset (make_patch: strands over the xy plane growing towards +z, the
// tilt leaning towards +x — the BTF frame of btf.h) is rendered under every (view, light) pair of
// the UBO2003 sampling (81 x 81 directions): for each view an orthographic image of the patch
// rectified onto its base plane (Framing::Tile, the way measured BTF images are rectified),
// `size` x `size` pixels covering one period, with an opaque base plane under the fibres (the
// acquisition's: half the strands' colour, patch_statistics), one
// image per light with self-shadowing between fibres (opacity shadow maps computed once per
// light). Each image is then low-pass filtered to K x K texels exactly as an import is
// (lowpass.h), image by image, so only one view's images are held at a time.

#include <pelt/btf/btf.h>
#include <pelt/strands/strands.h>

#include <cstdint>
#include <string>

namespace pelt {

struct BtfSynthOptions {
  std::string preset = "fur";  // fur, carpet or towel
  int k = 1;                   // texels a side after the low-pass filter
  int size = 64;               // pixels a side of each rendered image (>= k)
  uint64_t seed = 1;           // of the procedural patch
  float tile_size = 0.0f;      // patch period in strand units; 0: the acquisition's (patch_period)
  bool self_shadowing = true;
  FibreModel fibre =
      FibreModel::Chiang;  // how a fibre scatters (strands.h; the default is the closer to Cycles)
};

struct BtfSynthReport {
  size_t images = 0;       // rendered (view, light) images
  uint64_t raw_bytes = 0;  // images x size x size x 3: the renders as 8-bit RGB
};

// Renders and filters; throws UsageError for an unknown preset.
LowPassBtf synthesize_btf(const BtfSynthOptions& options, BtfSynthReport* report = nullptr);

}  // namespace pelt
