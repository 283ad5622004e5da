#include <pelt/render/pattern_pass.h>

#include <algorithm>
#include <bit>

#include "pattern_raster.h"

namespace pelt {
namespace {

// Texture fetch for the pattern pass: trilinear from the unit's mip pyramids; blended views are
// combined premultiplied (gray · alpha), so a view where the strand is absent adds no gray.
struct UnitSampler {
  const UnitTexture* tex;
  const UnitSupports* supports;
  // The union of the supports of the levels m's lookups read, at the highest rung of the ladder
  // at or below `cutoff` (m's smallest threshold): the whole image below the ladder.
  UnitTexture::UvBox support(const Micropolygon& m, float cutoff) const {
    const std::vector<float>& rungs = supports->cutoffs;
    const auto above = std::upper_bound(rungs.begin(), rungs.end(), cutoff);
    if (above == rungs.begin()) return {};
    const auto& by_view = supports->boxes[size_t(above - rungs.begin() - 1)];
    UnitTexture::UvBox b{1, 0, 1, 0};
    auto add = [&](const UnitTexture::UvBox& o) {
      if (!(o.u1 > o.u0 && o.v1 > o.v0)) return;
      b.u0 = std::min(b.u0, o.u0), b.u1 = std::max(b.u1, o.u1);
      b.v0 = std::min(b.v0, o.v0), b.v1 = std::max(b.v1, o.v1);
    };
    for (int i = 0; i < std::clamp<int>(m.images.count, 1, 3); ++i) {
      const UnitTexture::LevelChoice c = tex->levels_for(m.images.image[i], m.lod);
      const auto& levels = by_view[m.images.image[i]];
      add(levels[size_t(c.k)]);
      if (c.two) add(levels[size_t(c.k) + 1]);
    }
    return b;
  }
  struct Fetcher {
    UnitTexture::Fetcher view[3];
    float weight[3];
    int count;
    PELT_INLINE void operator()(float u, float v, float cutoff, float& ga, float& a) const {
      if (count == 1) return view[0](u, v, cutoff, ga, a);
      ga = a = 0.0f;
      float bound = 0.0f;  // the blend's alpha is at most its views' largest
      for (int i = 0; i < count; ++i) bound = std::max(bound, view[i].alpha_bound(u, v));
      if (bound + UnitTexture::kBoundMargin < cutoff) return;
      for (int i = 0; i < count; ++i) {
        float g1, a1;
        view[i](u, v, g1, a1);
        ga += weight[i] * g1, a += weight[i] * a1;
      }
    }
    // Four fetches, operator() lane by lane, bit for bit, each lane handed to each(i, ga, a) (see
    // UnitTexture::Fetcher::fetch4_each): batched for one view (the common case); for a blend,
    // each view's taps and bounds computed for the four lanes at once, and the lookups blended
    // for the lanes some view's bound passes (the blend's alpha bound is the largest of its
    // views': it passes where any of theirs does). A blend reports every lane asked for.
    template <class Each>
    PELT_INLINE void fetch4_each(F4 u, F4 v, float cutoff, int lanes, Each&& each) const {
      if (count == 1) return view[0].fetch4_each(u, v, cutoff, lanes, each);
      float ga[4], a[4];
      blend4(u, v, cutoff, lanes, ga, a);
      for (unsigned todo = unsigned(lanes); todo != 0; todo &= todo - 1) {
        const int i = std::countr_zero(todo);
        each(i, ga[i], a[i]);
      }
    }
    // Out of line, so that the single-view loop around fetch4_each stays small.
    [[gnu::noinline]] void blend4(F4 u, F4 v, float cutoff, int lanes, float ga[4], float a[4]) const {
      for (int i = 0; i < 4; ++i) ga[i] = a[i] = 0.0f;
      const int in = UnitTexture::Fetcher::inside4(u, v);
      UnitTexture::Fetcher::Taps4 t[3];
      int pass = 0;
      for (int j = 0; j < count; ++j) pass |= view[j].taps4(u, v, cutoff, t[j]);
      for (unsigned todo = unsigned(in & pass & lanes); todo != 0; todo &= todo - 1) {
        const int i = std::countr_zero(todo);
        float g = 0.0f, al = 0.0f;
        for (int j = 0; j < count; ++j) {
          const F4 s = view[j].sample4(t[j], i);
          g += weight[j] * s[0], al += weight[j] * s[1];
        }
        ga[i] = g, a[i] = al;
      }
    }
  };
  Fetcher prepare(const Micropolygon& m) const {
    Fetcher f;
    f.count = std::clamp<int>(m.images.count, 1, 3);
    for (int i = 0; i < f.count; ++i) {
      f.view[i] = tex->fetcher(m.images.image[i], m.lod);
      f.weight[i] = m.images.weight[i];
    }
    return f;
  }
};

}  // namespace

void unit_pattern_pass(const Camera& cam, const std::vector<Micropolygon>& mps, const UnitTexture& tex,
                       UnitSupports& supports, const Vec3* tints, const DepthImage* prepass,
                       const PatternParams& params, PatternScratch& scratch, Image& out,
                       const Image* body_tint, LocalMean* local) {
  const float lowest = params.lowest_threshold(), highest = std::max(lowest, params.smallest_threshold());
  if (lowest != supports.lowest || highest != supports.highest || supports.texture != &tex) {
    const int rungs = highest > lowest ? UnitSupports::kRungs : 0;
    supports.cutoffs.clear();
    supports.boxes.assign(size_t(rungs) + 1, {});
    for (int r = 0; r <= rungs; ++r) {
      const float c = r == 0 ? lowest : r == rungs ? highest : lowest + (highest - lowest) * float(r) / float(rungs);
      supports.cutoffs.push_back(c);
      auto& by_view = supports.boxes[size_t(r)];
      by_view.assign(size_t(tex.view_count()), {});
      for (int v = 0; v < tex.view_count(); ++v)
        for (int k = 0; k < tex.level_count(v); ++k) by_view[size_t(v)].push_back(tex.support(v, k, c));
    }
    supports.lowest = lowest, supports.highest = highest;
    supports.texture = &tex;
  }
  pattern_pass(cam, mps, UnitSampler{&tex, &supports}, tints, prepass, params, scratch, out, body_tint, local);
}

}  // namespace pelt
