#pragma once
// Prefiltered textures of a material unit's images, for the rasterizer's per-texel alpha test
// (paper §4.4): one mip pyramid per view, sampled bilinearly within a level and linearly
// between levels, so micropolygons a few pixels across neither alias nor shimmer.
//
// Texture coordinates: u = 0 at the image's left edge, 1 at its right edge; v = 0 at the image's
// bottom edge (the root end: the tilt axis points up the image), 1 at its top edge. Texel (i, j)
// of a w x h level (j counted from the bottom) has its centre at ((i + 0.5) / w, (j + 0.5) / h).
//
// Memory layout: every level of every view lives in one contiguous float array, level after
// level, view after view; a level is `w * h` texels stored row by row from the bottom row up,
// each texel two floats: gray premultiplied by alpha, then alpha. Storing premultiplied gray makes
// bilinear and mip averaging correct at the edges of the material (a transparent texel adds no
// gray); sample() divides back. Level 0 is the view's image; level k+1 halves each side (rounding
// down, at least 1) with an exact area average of level k, down to 1 x 1.

#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/core/simd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace pelt {

// A texture sample: straight (not premultiplied) linear gray, and alpha (coverage).
struct GrayAlpha {
  float gray = 0.0f;
  float alpha = 0.0f;
};

class UnitTexture {
 public:
  // Margin for rounding in the bilinear weights when comparing an alpha bound with a cutoff.
  static constexpr float kBoundMargin = 1e-6f;

  // A bilinear lookup's lower-left texel (from -1) and weights.
  struct Tap {
    int x0, y0;
    float fx, fy;
  };
  // Four of them, one per vector lane, with the indices of their alpha bounds and of their
  // first texels' floats (LevelView::bound() and bilinear()'s addresses).
  struct Tap4 {
    I4 bound, texel;
    F4 fx, fy;
  };
  // One level as the fetch reads it: its texels, its alpha bounds and its size, in one place. The
  // texels here are a copy with a one-texel border repeating the edge texels ((w + 2) x (h + 2)),
  // so a bilinear lookup reads two pairs of adjacent texels with no address clamping.
  struct LevelView {
    const float* texels = nullptr;  // padded, 2 floats per texel, rows bottom-up
    const float* amax = nullptr;    // (w + 1) x (h + 1)
    int w = 1, h = 1;
    float fw = 1, fh = 1;
    // u, v in [0, 1]: x, y >= -0.5, so floor is truncation less one below zero.
    PELT_INLINE Tap tap(float u, float v) const {
      const float x = u * fw - 0.5f, y = v * fh - 0.5f;
      const int x0 = int(x) - (x < 0.0f), y0 = int(y) - (y < 0.0f);
      return {x0, y0, x - float(x0), y - float(y0)};
    }
    PELT_INLINE float bound(const Tap& t) const { return amax[(t.y0 + 1) * (w + 1) + (t.x0 + 1)]; }
    // Four lookups' taps and bounds: tap() and bound() lane by lane, bit for bit.
    PELT_INLINE Tap4 tap4(F4 u, F4 v) const {
      const F4 x = u * fw - 0.5f, y = v * fh - 0.5f;
      // Truncation, plus the comparison mask (-1 where x < 0): floor for x >= -1.
      const I4 x0 = __builtin_convertvector(x, I4) + (x < 0.0f),
               y0 = __builtin_convertvector(y, I4) + (y < 0.0f);
      const I4 x1 = x0 + 1, y1 = y0 + 1;  // padded indices
      const I4 b = y1 * (w + 1) + x1;     // and y1 * (w + 2) + x1 = b + y1
      return {b, 2 * (b + y1), x - __builtin_convertvector(x0, F4), y - __builtin_convertvector(y0, F4)};
    }
    PELT_INLINE F4 bound4(const Tap4& t) const {
      // The indices are >= 0: read as unsigned they need no sign extension.
      return F4{amax[uint32_t(t.bound[0])], amax[uint32_t(t.bound[1])], amax[uint32_t(t.bound[2])],
                amax[uint32_t(t.bound[3])]};
    }
    // bilinear() of lane i: gray in lane 0 of the result, alpha in lane 1, the same arithmetic.
    PELT_INLINE F4 bilinear4(const Tap4& tp, int i) const {
      const float* p0 = texels + tp.texel[i];
      F4 r0, r1;
      std::memcpy(&r0, p0, sizeof r0);
      std::memcpy(&r1, p0 + 2 * (w + 2), sizeof r1);
      const F4 t = r0 + tp.fy[i] * (r1 - r0);
      return t + tp.fx[i] * (__builtin_shufflevector(t, t, 2, 3, 2, 3) - t);
    }
    PELT_INLINE void bilinear(const Tap& tp, float& g, float& a) const {
      // Rows y0 and y0 + 1, texels x0 and x0 + 1 (padded indices + 1): (g, a, g, a) each.
      typedef float V4 __attribute__((vector_size(16)));
      const float* p0 = texels + 2 * ((tp.y0 + 1) * (w + 2) + (tp.x0 + 1));
      V4 r0, r1;
      std::memcpy(&r0, p0, sizeof r0);
      std::memcpy(&r1, p0 + 2 * (w + 2), sizeof r1);
      const V4 t = r0 + tp.fy * (r1 - r0);
      g = t[0] + tp.fx * (t[2] - t[0]);
      a = t[1] + tp.fx * (t[3] - t[1]);
    }
  };

  struct Level {
    int width = 0, height = 0;
    size_t offset = 0;       // index of the level's first float in texels()
    size_t amax_offset = 0;  // index of the level's first entry in the alpha bounds
    size_t pad_offset = 0;   // index of the level's first float in the padded copy
  };

  UnitTexture() = default;
  // Builds one pyramid per image; each image must have 2 channels (straight gray, alpha).
  // With `preserve_coverage`, each coarser level's alpha is scaled up (never down) until the fraction of its
  // texels with alpha >= kCoverageThreshold reaches level 0's (after Castaño 2010, "Computing alpha
  // mipmaps"): plain averaging turns thin strands into faint alpha that the alpha test (§4.4)
  // then discards, so distant fur would thin out and vanish.
  explicit UnitTexture(const std::vector<const Image*>& images, bool preserve_coverage = true);
  static constexpr float kCoverageThreshold = 0.5f;

  // The strands' typical width in level-0 texels, measured across the image's rows (the strands
  // run up the image): the median length of the runs of texels with alpha >= kCoverageThreshold,
  // over every row of every view (the median, as strands that cross merge into fewer, longer
  // runs). 0 for images with no such texel. The micropolygons' mip level uses it (micropolygon_lod).
  float strand_width() const { return strand_width_; }

  int view_count() const { return int(first_level_.size()); }
  int level_count(int view) const { return count_[size_t(view)]; }
  const Level& level(int view, int k) const { return levels_[size_t(first_level_[size_t(view)] + k)]; }
  const std::vector<float>& texels() const { return texels_; }
  size_t memory_bytes() const { return (texels_.size() + padded_.size() + amax_.size()) * sizeof(float); }

  // Trilinear sample of `view` at (u, v) and level of detail `lod` (0 = full resolution; clamped
  // to the pyramid). Outside [0,1] x [0,1] (or for NaN coordinates) returns {0, 0}: nothing of
  // the material lies outside its image. Inside, addressing clamps to the edge texels.
  // Allocation-free and thread-safe.
  GrayAlpha sample(int view, float u, float v, float lod) const {
    if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f)) return {};
    const Level* lv = levels_.data() + first_level_[size_t(view)];
    const LevelChoice c = levels_for(view, lod);
    float g, a;
    bilinear(lv[c.k], u, v, g, a);
    if (c.two) {
      float g1, a1;
      bilinear(lv[c.k + 1], u, v, g1, a1);
      g += c.frac * (g1 - g);
      a += c.frac * (a1 - a);
    }
    return {a > 1e-6f ? g / a : 0.0f, a};
  }

  // A rectangle of texture coordinates.
  struct UvBox {
    float u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  };

  // The trilinear lookup of sample() with the level selection done once, for the many fetches
  // of one micropolygon (its view and level of detail are fixed). Returns gray premultiplied by
  // alpha, so a caller that rejects most fetches by alpha never divides. Bit for bit
  // sample()'s values: sample() = {a > 1e-6 ? ga / a : 0, a}.
  class Fetcher {
   public:
    PELT_INLINE void operator()(float u, float v, float& ga, float& a) const { (*this)(u, v, 0.0f, ga, a); }
    // The same, except that where the alpha is certainly below `cutoff` (the largest alpha of the
    // texels the lookup would read is, with a margin for rounding; between two levels, the blend
    // of the two levels' largest), it returns ga = a = 0 without reading them: the pattern
    // pass's alpha test rejects most fetches this way. Exact otherwise.
    PELT_INLINE void operator()(float u, float v, float cutoff, float& ga, float& a) const {
      ga = a = 0.0f;
      if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f)) return;
      const Tap t0 = l0_.tap(u, v);
      if (two_) {
        const Tap t1 = l1_.tap(u, v);
        if (blend_bound(l0_.bound(t0), l1_.bound(t1)) < cutoff) return;
        l0_.bilinear(t0, ga, a);
        float g1, a1;
        l1_.bilinear(t1, g1, a1);
        ga += f_ * (g1 - ga);
        a += f_ * (a1 - a);
      } else {
        if (l0_.bound(t0) + kBoundMargin < cutoff) return;
        l0_.bilinear(t0, ga, a);
      }
    }
    // Four lookups with a cutoff at once, for the lanes whose bit is set in `lanes` (the others
    // return 0): the operator() above lane by lane, bit for bit. Coordinates, taps and alpha
    // bounds are computed for the four lanes together; the texel reads (a different address
    // per lane) one lane at a time, only for the lanes whose bound passes.
    PELT_INLINE void fetch4(F4 u, F4 v, float cutoff, int lanes, float ga[4], float a[4]) const {
      for (int i = 0; i < 4; ++i) ga[i] = a[i] = 0.0f;
      fetch4_each(u, v, cutoff, lanes, [&](int i, float g, float al) { ga[i] = g, a[i] = al; });
    }
    // fetch4() for a caller that takes the lanes one at a time: each(i, gray_times_alpha, alpha)
    // for the lanes set in `lanes` whose alpha may reach `cutoff` (all of them when cutoff <= 0),
    // with fetch4()'s values; the lanes it leaves out have alpha 0 < cutoff. No arrays: the lanes
    // the alpha bound rejects (most) cost nothing after the bound test.
    template <class Each>
    PELT_INLINE void fetch4_each(F4 u, F4 v, float cutoff, int lanes, Each&& each) const {
      two_ ? fetch4_each<true>(u, v, cutoff, lanes, each) : fetch4_each<false>(u, v, cutoff, lanes, each);
    }
    // fetch4() in two halves, for a caller that blends several fetchers' lookups at the same
    // coordinates (the taps then computed once per fetcher, not again for the bound). taps4: the
    // taps of four lookups inside the image (u, v in [0, 1]; the caller checks, inside4()), and bit i set
    // where lane i's alpha may reach `cutoff`. sample4: lane i's lookup, gray premultiplied by
    // alpha in lane 0 of the result and alpha in lane 1, operator()'s values bit for bit.
    struct Taps4 {
      Tap4 t0, t1;
    };
    PELT_INLINE int taps4(F4 u, F4 v, float cutoff, Taps4& t) const {
      return two_ ? taps4<true>(u, v, cutoff, t) : taps4<false>(u, v, cutoff, t);
    }
    PELT_INLINE F4 sample4(const Taps4& t, int i) const {
      return two_ ? sample4<true>(t, i) : sample4<false>(t, i);
    }
    // Bit i set where lane i lies inside the image; lanes outside it (or NaN) are moved to (0, 0),
    // an address in range, so that taps4() may read them (their results are to be discarded).
    PELT_INLINE static int inside4(F4& u, F4& v) {
      const I4 in = (u >= 0.0f) & (u <= 1.0f) & (v >= 0.0f) & (v <= 1.0f);
      u = in ? u : 0.0f, v = in ? v : 0.0f;
      return lane_bits(in);
    }
    // An upper bound of the alpha at (u, v) (0 outside the image).
    float alpha_bound(float u, float v) const {
      if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f)) return 0.0f;
      const float b0 = l0_.bound(l0_.tap(u, v));
      return two_ ? std::max(b0, l1_.bound(l1_.tap(u, v))) : b0;
    }

   private:
    friend class UnitTexture;
    // fetch4_each(), taps4() and sample4() with the number of levels known at compile time (no
    // per-lane branch on it).
    template <bool kTwo, class Each>
    PELT_INLINE void fetch4_each(F4 u, F4 v, float cutoff, int lanes, Each& each) const {
      const int in = inside4(u, v);
      Taps4 t;
      const int sampled = in & taps4<kTwo>(u, v, cutoff, t) & lanes;
      for (unsigned todo = unsigned(sampled); todo != 0; todo &= todo - 1) {
        const int i = std::countr_zero(todo);
        const F4 s = sample4<kTwo>(t, i);
        each(i, s[0], s[1]);
      }
      if (!(cutoff > 0.0f)) {  // alpha 0 passes too: the lanes outside the image
        for (unsigned todo = unsigned(lanes & ~sampled); todo != 0; todo &= todo - 1)
          each(std::countr_zero(todo), 0.0f, 0.0f);
      }
    }
    template <bool kTwo>
    PELT_INLINE int taps4(F4 u, F4 v, float cutoff, Taps4& t) const {
      t.t0 = l0_.tap4(u, v);
      if constexpr (kTwo) {
        t.t1 = l1_.tap4(u, v);
        return lane_bits(~(blend_bound(l0_.bound4(t.t0), l1_.bound4(t.t1)) < cutoff));
      }
      return lane_bits(~(l0_.bound4(t.t0) + kBoundMargin < cutoff));
    }
    template <bool kTwo>
    PELT_INLINE F4 sample4(const Taps4& t, int i) const {
      F4 s = l0_.bilinear4(t.t0, i);
      if constexpr (kTwo) s += f_ * (l1_.bilinear4(t.t1, i) - s);
      return s;
    }
    // An upper bound of the blend a0 + f_ (a1 - a0) of two levels' lookups whose alphas are at
    // most b0 and b1 (scalar or four lanes): the same blend of the bounds, plus a margin for the
    // rounding of the two blends (a few ulps). Tighter than the larger bound: between levels it
    // rejects the lookups only one level's texels would let through.
    template <class T>
    PELT_INLINE T blend_bound(T b0, T b1) const {
      return b0 + f_ * (b1 - b0) + 2 * kBoundMargin;
    }
    LevelView l0_, l1_;
    float f_ = 0.0f;
    bool two_ = false;
  };
  // The levels a lookup at `lod` reads: k, and k + 1 blended by `frac` when `two` (lod clamped
  // to the pyramid, NaN read as 0). sample() and fetcher() choose them this way.
  struct LevelChoice {
    int k = 0;
    float frac = 0.0f;
    bool two = false;
  };
  LevelChoice levels_for(int view, float lod) const {
    const int n = count_[size_t(view)];
    float l = lod > 0.0f ? lod : 0.0f;  // also maps NaN to 0
    if (l > float(n - 1)) l = float(n - 1);
    LevelChoice c;
    c.k = int(l);
    c.frac = l - float(c.k);
    c.two = c.frac > 0.0f && c.k + 1 < n;
    return c;
  }
  Fetcher fetcher(int view, float lod) const {
    const Level* lv = levels_.data() + first_level_[size_t(view)];
    const LevelChoice c = levels_for(view, lod);
    Fetcher f;
    f.f_ = c.frac;
    f.two_ = c.two;
    f.l0_ = level_view(lv[c.k]);
    if (c.two) f.l1_ = level_view(lv[c.k + 1]);
    return f;
  }

  // The part of the image where a lookup at level k of `view` can return alpha >= cutoff (a
  // conservative box; the whole image for cutoff <= 0). Fragments outside it fail an alpha test
  // at cutoff, so a micropolygon can be drawn cropped to it.
  UvBox support(int view, int k, float cutoff) const;

  // Bilinear sample of one level (same conventions as sample()).
  GrayAlpha sample_level(int view, int k, float u, float v) const {
    if (!(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f)) return {};
    float g, a;
    bilinear(level(view, k), u, v, g, a);
    return {a > 1e-6f ? g / a : 0.0f, a};
  }

  // The level of detail for a screen-pixel footprint of (du, dv) in texture coordinates (the
  // larger of the two screen axes' changes): log2 of the texels per pixel at level 0.
  float lod(int view, float du, float dv) const {
    const Level& l0 = levels_[size_t(first_level_[size_t(view)])];
    const float t = std::max(std::abs(du) * float(l0.width), std::abs(dv) * float(l0.height));
    return t > 1.0f ? std::log2(t) : 0.0f;
  }

 private:
  LevelView level_view(const Level& L) const {
    return {padded_.data() + L.pad_offset,
            amax_.data() + L.amax_offset,
            L.width,
            L.height,
            float(L.width),
            float(L.height)};
  }
  PELT_INLINE void bilinear(const Level& L, float u, float v, float& g, float& a) const {
    const LevelView lv = level_view(L);
    lv.bilinear(lv.tap(u, v), g, a);
  }

  std::vector<float> texels_;
  std::vector<float> padded_;  // per level, the texels with a border (see LevelView)
  std::vector<float> amax_;    // per level, the alpha bounds of its bilinear lookups (see the constructor)
  std::vector<Level> levels_;
  std::vector<int> first_level_;  // per view: index of its level 0 in levels_
  std::vector<int> count_;        // per view: number of levels
  float strand_width_ = 0.0f;
};

}  // namespace pelt
