#pragma once
// The pattern pass (paper §4.4): micropolygons drawn order-free with a z-buffer and a per-texel
// alpha test, for K alpha thresholds at once, then averaged.
//
// Order-free: each of the K layers keeps, per pixel, the nearest fragment whose texel alpha passes
// that layer's threshold. Depth ties between micropolygons are broken by the surface point's
// index (the depth and the index form one 64-bit key), so the result is the same bit for bit
// whatever order the micropolygons are drawn in and however the work is split between threads.
//
// All K layers are filled in one traversal of the geometry: rasterization, interpolation and the
// texture fetch are shared, only the test and the write are per layer (docs/design.md, "Order-free
// transparency"). A K-pass reference (single_traversal = false) runs the same code once per threshold and
// must give the identical image.
//
// The layer written is gray + coverage (2 channels) for per-pixel compositing, or RGB + coverage
// (4 channels) when each micropolygon carries its own tint (per-image compositing, §4.5).
// Coverage is the fraction of thresholds that drew; gray/RGB is the mean of the layers that drew.

#include <pelt/core/image.h>
#include <pelt/material/unit_texture.h>
#include <pelt/raster/camera.h>
#include <pelt/raster/rasterizer.h>
#include <pelt/raster/tiles.h>
#include <pelt/render/micropolygons.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace pelt {

class LocalMean;  // render/composite.h

// At most this many alpha thresholds (the scene file's pattern.thresholds, the GL backend's
// layers, the viewer's panel).
inline constexpr size_t kMaxThresholds = 8;

// How a micropolygon's mip level is chosen (micropolygon_lod): from the unit's strand width
// (a sub-pixel strand stays a line about a pixel wide) or from the pixel footprint alone.
enum class MipLevel { Strand, Footprint };
inline constexpr auto kMipLevelNames =
    name_table<MipLevel>({{MipLevel::Strand, "strand"}, {MipLevel::Footprint, "footprint"}});

// The scene file's "pattern" section (docs/scene.md).
struct PatternDesc {
  MipLevel mip_level = MipLevel::Strand;
  // The strand rule's limit: at most this many levels finer than the footprint's (0: the
  // footprint's level; at most kMaxSharpen). See micropolygon_lod and docs/fidelity.md,
  // "Session 12": against the 256-sample references, 3 (a sub-pixel strand drawn a pixel wide)
  // gives the bunny 1.34 times the path tracer's strand contrast; 0.5-1 with thresholds 0.3, 0.5,
  // 0.7 about 1.0-1.1, but the coarser levels let more fragments through the pattern pass's
  // alpha test (13 % more instructions a frame with both), which the paper's scene cannot
  // afford at 60 fps yet; so 3 stays the default.
  float mip_sharpen = 3.0f;
  // The paper's (§4.4). Against the 256-sample references (docs/fidelity.md, "Session 12") three
  // spread over 0.3-0.7 are closer (a softer coverage ramp at a tuft's edge; the layers' hard tuft
  // outlines, which read as gradients across the strands, weigh less) but let 3.5 % more
  // fragments through, which takes the paper's scene just under 60 fps: not the default yet.
  std::vector<float> thresholds{0.4f, 0.5f, 0.6f};
  bool single_traversal = true;  // all thresholds in one traversal
  // Gray of the body where no micropolygon covers it (gaps between strands); NaN = half the
  // unit's mean gray; negative = not drawn (transparent).
  float body_gray = std::numeric_limits<float>::quiet_NaN();
  // Each micropolygon's thresholds lowered together by its own offset in [0, jitter) (a hash of
  // its point, stable from frame to frame): a texel of alpha a below the lowest threshold t is
  // then drawn by the fraction (t - a) / jitter of the micropolygons instead of by none, so thin
  // strand tips and overlapping fringes add up to fractional coverage (the idea of hashed alpha
  // testing, Wyman & McGuire 2017, per micropolygon so that the layers stay ordered; downward
  // only, so no texel the paper's test draws is dropped and no hole opens). 0: the paper's fixed
  // thresholds. The default since session 9 (docs/fidelity.md): with the acquired data, the
  // bounce and the curved horizon, 0.3 takes the fur's band IoU over 0.90 (bunny 0.868 -> 0.905,
  // cat 0.891 -> 0.931) and raises low-pass SSIM and luminance toward the references', with no
  // dark pixel; the fur's strand contrast falls (0.69 -> 0.60). (In session 6, with the
  // synthetic data, it let two dark towel pixels in and stayed off.)
  float threshold_jitter = 0.3f;
  // Per pixel, the pattern's gray is divided by its local mean (LocalMean, render/composite.h)
  // over blocks of this fraction of the micropolygon height on screen (a power of two in
  // pixels), so that it is a mean-1 modulation at the fur's scale: the BTF is the material's
  // appearance low-pass filtered to that scale, and the product's low-pass is then the BTF's,
  // whatever the thresholds, the jitter and the body gray do to the pattern's coverage. 0: the
  // pattern as drawn (before session 13). The default since session 13 (docs/fidelity.md):
  // low-pass SSIM up on every reference (bunny 0.895 -> 0.930, towel 0.846 -> 0.950), the mean
  // luminance the BTF's own.
  float local_mean = 0.25f;
};

// The threshold offset of the micropolygon of point `id` (PatternDesc::threshold_jitter), the
// same on the CPU and in the GL shaders: a PCG-style integer hash to 24 bits, mapped to
// (-jitter, 0].
inline float threshold_offset(uint32_t id, float jitter) {
  uint32_t h = id * 747796405u + 2891336453u;
  h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
  h = (h >> 22u) ^ h;
  const float u = float(h >> 8u) * (1.0f / 16777216.0f);
  return -u * jitter;
}

// A threshold `t` moved by a micropolygon's offset `d`, kept within [1e-3, 1]: alpha 0 never
// passes, alpha 1 always does (the clamp keeps the thresholds' order). The pattern pass's writes
// and its crops (PatternParams::smallest_threshold) use this one rule.
inline float jittered_threshold(float t, float d) {
  return std::clamp(t + d, 1e-3f, 1.0f);
}

// What the pattern pass reads (Scene derives it from the PatternDesc).
struct PatternParams {
  std::vector<float> thresholds = PatternDesc{}.thresholds;
  bool single_traversal = PatternDesc{}.single_traversal;
  int tile_size = 64;
  // What the body shows where the depth prepass drew it and no micropolygon covers it (gaps
  // between strands): this gray, counted as drawn. Negative: the body is not drawn (coverage 0).
  float base_gray = -1.0f;
  float threshold_jitter = 0.0f;  // PatternDesc::threshold_jitter
  // The smallest threshold any micropolygon uses (what the texture supports are cut at), never
  // below 1e-3 so that a texel of alpha 0 is never drawn.
  float lowest_threshold() const { return std::max(1e-3f, smallest_threshold() - threshold_jitter); }
  // The smallest of the thresholds as given (before any jitter).
  float smallest_threshold() const {
    return thresholds.empty() ? 0.5f : *std::min_element(thresholds.begin(), thresholds.end());
  }
  // The smallest threshold of the micropolygon of point `id`: the smallest given, lowered by its
  // jitter (threshold_offset), within [1e-3, 1] as the pattern pass's writes have it.
  float smallest_threshold(uint32_t id) const {
    const float t = smallest_threshold();
    return threshold_jitter > 0.0f ? jittered_threshold(t, threshold_offset(id, threshold_jitter)) : t;
  }
};

// Reusable buffers for the pattern pass (keep one per renderer to avoid per-frame allocation).
struct PatternScratch {
  struct Quad {
    int32_t x[4], y[4];  // fixed point screen corners
    float z[4], inv_w[4];
    float zmin;  // nearest corner: tiles draw their quads nearest first
    PixelRect bounds;
    // The part [u0, u0 + du] x [v0, v0 + dv] of the micropolygon drawn (its texture's support;
    // all of it, 0 and 1, when the sampler gives none); the corners above are that part's.
    float u0, du, v0, dv;
    uint32_t mp;
  };
  std::vector<Quad> quads;
  std::vector<ScreenTriangle> clipped;  // near-plane-clipped halves
  std::vector<uint32_t> clipped_mp;
  std::vector<uint8_t> clipped_half;
  std::vector<uint8_t> needs_clip;  // per micropolygon: crosses the near plane or the guard band
  TileGrid grid, clipped_grid;
};

// Statistics of one pass.
struct PatternStats {
  size_t quads = 0, clipped_triangles = 0, bin_entries = 0;
};

// The unit's alpha supports per view and mip level, at a ladder of cutoffs from the smallest
// threshold any micropolygon uses (PatternParams::lowest_threshold) up to the smallest of the
// thresholds as given, kept between frames: the pattern pass crops each quad to the part of its
// texture that can pass its own smallest threshold (lowered by its jitter), read at the highest
// rung at or below it.
struct UnitSupports {
  static constexpr int kRungs = 8;  // rungs above the lowest (0 without jitter)
  const UnitTexture* texture = nullptr;
  float lowest = -1.0f, highest = -1.0f;  // the ladder's ends
  std::vector<float> cutoffs;             // the rungs, increasing
  // boxes[rung][view][level]
  std::vector<std::vector<std::vector<UnitTexture::UvBox>>> boxes;
};

// The pattern pass (render/pattern_raster.h) with the material unit's texture as the sampler:
// trilinear from its mip pyramids, blended views combined premultiplied. `supports` is refreshed
// when the thresholds, the jitter or the texture change.
void unit_pattern_pass(const Camera& cam, const std::vector<Micropolygon>& mps, const UnitTexture& tex,
                       UnitSupports& supports, const Vec3* tints, const DepthImage* prepass,
                       const PatternParams& params, PatternScratch& scratch, Image& out,
                       const Image* body_tint = nullptr, LocalMean* local = nullptr);

}  // namespace pelt
