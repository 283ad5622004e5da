#pragma once
// The pattern pass's implementation (private to the render module), templated on the texture
// sampler so the per-fragment fetch inlines. What a sampler must provide is the concept
// PatternSampler below; the optional batched fetches and the crop are the concepts after it.
// See pattern_pass.h for what the pass computes.

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/core/simd.h>
#include <pelt/material/unit_texture.h>
#include <pelt/render/composite.h>
#include <pelt/render/pattern_pass.h>

#include <algorithm>
#include <bit>
#include <concepts>
#include <cstring>
#include <limits>

namespace pelt {

// A texture lookup set up once per micropolygon (its images and mip level m.lod are fixed):
//   f(u, v, cutoff, gray_times_alpha, alpha)
// u, v in [0, 1], v = 0 at the root end; gray premultiplied by alpha, so the many fetches the
// alpha test rejects never divide. Where the alpha is certainly below `cutoff` (the smallest
// threshold) it may return alpha 0 without looking the texels up.
template <class F>
concept PatternFetcher = requires(const F& f, float u, float v, float cutoff, float& ga, float& a) {
  f(u, v, cutoff, ga, a);
};

// What the pattern pass samples its micropolygons' textures with: prepare(m) gives m's fetcher.
template <class S>
concept PatternSampler = requires(const S& s, const Micropolygon& m) {
  { s.prepare(m) } -> PatternFetcher;
};

// A fetcher that also does four fetches at once, for the lanes whose bit is set in `lanes` (0 in
// the others), giving operator()'s values lane by lane.
template <class F>
concept BatchFetcher = PatternFetcher<F> &&
    requires(const F& f, F4 u, F4 v, float cutoff, int lanes, float* ga, float* a) {
  f.fetch4(u, v, cutoff, lanes, ga, a);
};

// A callable taking one lane's sample: each(lane, gray_times_alpha, alpha).
struct LaneSink {
  void operator()(int, float, float) const;
};
// A fetcher that hands four fetches' lanes straight to a callable, and may leave out the lanes
// whose alpha is certainly below `cutoff`.
template <class F>
concept LaneFetcher = PatternFetcher<F> &&
    requires(const F& f, F4 u, F4 v, float cutoff, int lanes, LaneSink each) {
  f.fetch4_each(u, v, cutoff, lanes, each);
};

// A sampler that knows the (u, v) rectangle outside which m's alpha is below cutoff: m is then
// drawn cropped to it (micropolygons are parallelograms, so the crop is exact), which skips the
// fragments that would fail the alpha test anyway (the strand images are mostly transparent).
template <class S>
concept CroppingSampler = PatternSampler<S> && requires(const S& s, const Micropolygon& m, float cutoff) {
  { s.support(m, cutoff) } -> std::same_as<UnitTexture::UvBox>;
};

namespace pattern_detail {

inline constexpr uint64_t kEmpty = ~uint64_t(0);
inline constexpr uint32_t kBodyId = 0xffffffffu;

inline uint64_t depth_key(float z, uint32_t id) {
  return (uint64_t(std::bit_cast<uint32_t>(std::max(z, 0.0f))) << 32) | id;
}

// The part of m the sampler says can pass an alpha test at `cutoff` (everything by default).
template <PatternSampler Sampler>
UnitTexture::UvBox support_of(const Sampler& sampler, const Micropolygon& m, float cutoff) {
  if constexpr (CroppingSampler<Sampler>) {
    return sampler.support(m, cutoff);
  } else {
    return {};
  }
}

// The corners of the part [b.u0, b.u1] x [b.v0, b.v1] of a parallelogram micropolygon.
inline void cropped_corners(const Micropolygon& m, const UnitTexture::UvBox& b, Vec3 out[4]) {
  const Vec3 o = m.corner[0], eu = m.corner[1] - m.corner[0], ev = m.corner[3] - m.corner[0];
  out[0] = o + b.u0 * eu + b.v0 * ev;
  out[1] = o + b.u1 * eu + b.v0 * ev;
  out[2] = o + b.u1 * eu + b.v1 * ev;
  out[3] = o + b.u0 * eu + b.v1 * ev;
}

// Four fetches (the lanes set in `lanes`; 0 in the others), batched where the Fetcher can.
template <PatternFetcher Fetcher>
PELT_INLINE void fetch4(const Fetcher& f, F4 u, F4 v, float cutoff, int lanes, float ga[4], float a[4]) {
  if constexpr (BatchFetcher<Fetcher>) {
    f.fetch4(u, v, cutoff, lanes, ga, a);
  } else {
    for (int i = 0; i < 4; ++i) ga[i] = a[i] = 0.0f;
    for (unsigned todo = unsigned(lanes); todo != 0; todo &= todo - 1) {
      const int i = std::countr_zero(todo);
      f(u[i], v[i], cutoff, ga[i], a[i]);
    }
  }
}

// fetch4() for the lanes in `lanes`, handed to each(i, gray_times_alpha, alpha) one at a time;
// lanes whose alpha is certainly below `cutoff` may be left out (where the Fetcher can say so).
template <PatternFetcher Fetcher, class Each>
PELT_INLINE void fetch4_each(const Fetcher& f, F4 u, F4 v, float cutoff, int lanes, Each&& each) {
  if constexpr (LaneFetcher<Fetcher>) {
    f.fetch4_each(u, v, cutoff, lanes, each);
  } else {
    float ga[4], a[4];
    fetch4(f, u, v, cutoff, lanes, ga, a);
    for (unsigned todo = unsigned(lanes); todo != 0; todo &= todo - 1) {
      const int i = std::countr_zero(todo);
      each(i, ga[i], a[i]);
    }
  }
}

// What every tile reads.
struct PatternTileContext {
  const Camera& cam;
  const std::vector<Micropolygon>& mps;
  const std::vector<PatternScratch::Quad>& quads;
  const PatternScratch& scratch;
  const Vec3* tints;
  const DepthImage* prepass;
  const PatternParams& settings;
  const Image* body_tint;
  Image& out;
  LocalMean* local;  // when given, each tile adds its blocks once it is resolved
};

// The tile buffers' layout: the tile's pixel p (row by row, the tile's width a row) has its key
// in layer k at keys[k * L + p] and its colour at col[(k * L + p) * C + ch], L = layer_size():
// every layer is contiguous, so four pixels' keys in one layer are one load (or two).
inline size_t layer_size(const PatternParams& s) {
  return size_t(s.tile_size) * size_t(s.tile_size);
}
// Keys after the buffer for the loads of four pixels that reach up to three past a span's end.
inline constexpr size_t kKeySlack = 4;

// depth_key() of four fragments with the ids in `id`: lanes 0, 1 in k01, lanes 2, 3 in k23.
PELT_INLINE void depth_keys4(F4 z, I4 id, U2& k01, U2& k23) {
  const I4 zb = I4(z < 0.0f ? F4{} : z);  // std::max(z, 0.0f): NaN and -0 kept as they are
  k01 = U2(__builtin_shufflevector(id, zb, 0, 4, 1, 5));
  k23 = U2(__builtin_shufflevector(id, zb, 2, 6, 3, 7));
}

// One tile of the pattern pass, in its stages: K layers initialised from the depth prepass
// (init_layers), every micropolygon binned to the tile drawn into them (traverse: nearest first,
// which lets the early depth test skip more fetches; the result does not depend on the order),
// then resolved into the output (resolve). Only the pixels some micropolygon's bounding box can
// reach get layers (find_reach); the others take the prepass alone (prepass_only). KT is K when
// known at compile time (the layer loops unroll), 0 otherwise; kColor: RGB layers (per-image
// tints). `keys` and `col` are the tile's layer buffers (layout: layer_size()).
template <int KT, bool kColor, class Sampler>
class PatternTile {
 public:
  static constexpr int C = kColor ? 3 : 1;

  PatternTile(const PatternTileContext& c, const Sampler& sampler, int tile, int K_dyn, uint64_t* keys,
              float* col, std::vector<uint32_t>& order)
      : c_(c),
        sampler_(sampler),
        tile_(tile),
        K_(KT > 0 ? KT : K_dyn),
        L_(layer_size(c.settings)),
        grid_(c.scratch.grid),
        cgrid_(c.scratch.clipped_grid),
        r_(grid_.tile_rect(tile)),
        tw_(r_.x1 - r_.x0),
        base_(c.settings.base_gray),
        prepass_(c.prepass),
        zs_(prepass_ ? prepass_->channels() : 1),
        body_tint_(kColor ? c.body_tint : nullptr),
        keys_(keys),
        col_(col),
        order_(order) {
    for (int k = 0; k < K_; ++k)
      thr_[k] = c.settings.thresholds[size_t(k)], thr_min_ = std::min(thr_min_, thr_[k]);
    jitter_ = c.settings.threshold_jitter;
  }

  // The whole tile.
  void run() {
    if (grid_.begin(tile_) == grid_.end(tile_) && cgrid_.begin(tile_) == cgrid_.end(tile_)) {
      // No micropolygon touches this tile.
      for (int y = r_.y0; y < r_.y1; ++y) prepass_only(y, r_.x0, r_.x1);
      add_to_local_mean();
      return;
    }
    find_reach();
    init_layers();
    if (c_.settings.single_traversal) {
      traverse<true>(0, K_);
    } else {
      for (int k = 0; k < K_; ++k) traverse<false>(k, k + 1);
    }
    resolve();
    add_to_local_mean();
  }

  // The tile's blocks of the local mean, while its pixels are in cache (the tile is made of whole
  // blocks: LocalMean's blocks are powers of two up to the tile size).
  void add_to_local_mean() const {
    if (c_.local) c_.local->add_region(c_.out, r_.x0, r_.y0, r_.x1, r_.y1);
  }

  // The body's value at a pixel where the prepass drew it (base: the base gray, tint: the body's
  // tint image or null). Callers pass their own copies: the float stores of their loops could
  // alias the members.
  static float body_value(float base, const Image* tint, int x, int y, int ch) {
    return base * (tint ? tint->at(x, y, ch) : 1.0f);
  }

  // Where no layer is drawn: the body (where the prepass drew it) or nothing, for [xa, xb) of row y.
  void prepass_only(int y, int xa, int xb) const {
    if (xa >= xb) return;
    const float base = base_;
    const Image* const tint = body_tint_;
    const int zs = zs_;
    float* o = c_.out.pixel(xa, y);
    if (!prepass_ || !(base >= 0)) {
      std::fill(o, o + size_t(xb - xa) * (C + 1), 0.0f);
      return;
    }
    const float* zp = prepass_->pixel(xa, y);
    int x = xa;
    if constexpr (!kColor) {
      if (zs == 1) {  // four pixels at a time: (base, 1) on the body, (0, 0) elsewhere
        const F4 g4 = F4{} + body_value(base, tint, xa, y, 0), one = F4{} + 1.0f;
        for (; x + 4 <= xb; x += 4, zp += 4, o += 8) {
          F4 z;
          std::memcpy(&z, zp, sizeof z);
          const I4 body = finite4(z);
          const F4 g = body ? g4 : F4{}, a = body ? one : F4{};
          const F4 lo = __builtin_shufflevector(g, a, 0, 4, 1, 5),
                   hi = __builtin_shufflevector(g, a, 2, 6, 3, 7);
          std::memcpy(o, &lo, sizeof lo);
          std::memcpy(o + 4, &hi, sizeof hi);
        }
      }
    }
    for (; x < xb; ++x, zp += zs, o += C + 1) {
      const bool body = std::isfinite(*zp);
      for (int ch = 0; ch < C; ++ch) o[ch] = body ? body_value(base, tint, x, y, ch) : 0.0f;
      o[C] = body ? 1.0f : 0.0f;
    }
  }

  // The pixels a fragment can reach: the rows some micropolygon's bounding box covers, and the
  // columns [x0, x1) the boxes cover together (one interval for the tile, so the loops over it
  // keep one length). The other pixels resolve to the prepass alone, written directly.
  void find_reach() {
    auto cover = [&](const PixelRect& b) {
      const int ya = std::max(b.y0, r_.y0) - r_.y0, yb = std::min(b.y1, r_.y1) - r_.y0;
      const int xa = std::max(b.x0, r_.x0), xb = std::min(b.x1, r_.x1);
      if (ya >= yb || xa >= xb) return;
      rows_ |= (yb - ya >= 64 ? ~uint64_t(0) : ((uint64_t(1) << (yb - ya)) - 1)) << ya;
      x0_ = std::min(x0_, xa), x1_ = std::max(x1_, xb);
    };
    x0_ = r_.x1, x1_ = r_.x0;
    for (const uint32_t* it = grid_.begin(tile_); it != grid_.end(tile_); ++it) cover(c_.quads[*it].bounds);
    for (const uint32_t* it = cgrid_.begin(tile_); it != cgrid_.end(tile_); ++it)
      cover(c_.scratch.clipped[*it].bounds);
    if (x0_ >= x1_) x0_ = x1_ = r_.x0;
  }
  bool covered(int y) const { return r_.y1 - r_.y0 > 64 || ((rows_ >> (y - r_.y0)) & 1) != 0; }

  // Every layer starts at the depth prepass (the body), or empty. Colours are written only with
  // a micropolygon's key: a layer still holding the body's key takes the body's colour at the
  // resolve.
  void init_layers() {
    const int K = KT > 0 ? KT : K_;  // a constant where known: the layer loops unroll
    for (int y = r_.y0; y < r_.y1; ++y) {
      if (!covered(y)) continue;
      uint64_t* kp = keys_ + size_t(y - r_.y0) * tw_ + size_t(x0_ - r_.x0);
      const int n = x1_ - x0_;
      int i = 0;
      if (prepass_ && zs_ == 1) {  // four pixels at a time
        const float* zp = prepass_->pixel(x0_, y);
        for (; i + 4 <= n; i += 4) {
          F4 z;
          std::memcpy(&z, zp + i, sizeof z);
          const I4 fin = finite4(z);
          U2 k01, k23;
          depth_keys4(z, I4{} + int32_t(kBodyId), k01, k23);
          k01 |= ~U2(__builtin_shufflevector(fin, fin, 0, 0, 1, 1));  // kEmpty: all bits set
          k23 |= ~U2(__builtin_shufflevector(fin, fin, 2, 2, 3, 3));
          for (int k = 0; k < K; ++k) {
            std::memcpy(kp + k * L_ + i, &k01, sizeof k01);
            std::memcpy(kp + k * L_ + i + 2, &k23, sizeof k23);
          }
        }
      }
      for (; i < n; ++i) {
        const float z = prepass_ ? prepass_->at(x0_ + i, y, 0) : std::numeric_limits<float>::infinity();
        const uint64_t key = std::isfinite(z) ? depth_key(z, kBodyId) : kEmpty;
        for (int k = 0; k < K; ++k) kp[k * L_ + i] = key;
      }
    }
  }

  // The writes into layers [kb, ke) of the tile. It holds its own copies of what the writes read:
  // the writes' stores (64-bit keys, floats) could alias the tile's members of those types, which
  // would then be read again after every store.
  template <bool kAll>
  struct LayerWriter {
    uint64_t* keys;
    float* col;
    size_t L;
    float min_threshold;
    float thr[8];
    int k0, k1;
    const uint64_t* far_keys;  // the layer of the largest threshold: the early depth test
    // The layer range, a constant where the layer loops can unroll.
    PELT_INLINE int kb() const { return kAll ? 0 : k0; }
    PELT_INLINE int ke() const { return kAll && KT > 0 ? KT : k1; }

    // The same writes with every threshold moved by `d` (a micropolygon's threshold offset): its
    // layers stay in threshold order, so a fragment a layer takes passes every lower one's test.
    PELT_INLINE LayerWriter shifted(float d) const {
      LayerWriter o = *this;
      o.min_threshold = jittered_threshold(o.min_threshold, d);
      for (float& t : o.thr) t = jittered_threshold(t, d);
      return o;
    }

    // The writes at pixel p of a fragment with depth key `key` that passed the depth test, given
    // its sample (gray premultiplied by alpha, alpha).
    PELT_INLINE void write(size_t p, uint64_t key, const Vec3& tint, float ga, float a) const {
      if (!(a >= min_threshold)) return;
      const float g = a > 1e-6f ? ga / a : 0.0f;
      uint64_t* kp = keys + p;
      float* cp = col + p * C;
      for (int k = kb(), e = ke(); k < e; ++k) {
        if (a >= thr[k] && key < kp[k * L]) {
          kp[k * L] = key;
          if constexpr (kColor) {
            float* q = cp + k * L * 3;
            q[0] = g * tint.x, q[1] = g * tint.y, q[2] = g * tint.z;
          } else {
            cp[k * L] = g;
          }
        }
      }
    }
    // write() of four fragments at once, at the pixels p .. p + 3 with the keys in k01, k23
    // (lanes 0, 1 and 2, 3), for the lanes set in `lanes` (gray layers only). Branch free:
    // whether a layer takes a fragment depends on its alpha and depth, hard to predict, so every
    // layer's four keys and colours are stored, the old ones in the lanes that do not take one.
    // The lanes outside `lanes` are stored unchanged (the buffers have room for them).
    PELT_INLINE void write4(size_t p, U2 k01, U2 k23, int lanes, F4 ga, F4 a) const {
      const I4 in = (I4{1, 2, 4, 8} & lanes) != 0;
      const F4 g = a > 1e-6f ? ga / a : F4{};  // the lanes of alpha 0 (or NaN) take no layer
      uint64_t* kp = keys + p;
      float* cp = col + p;
      for (int k = kb(), e = ke(); k < e; ++k) {
        const I4 pass = in & (a >= thr[k]);
        U2 o01, o23;
        std::memcpy(&o01, kp + k * L, sizeof o01);
        std::memcpy(&o23, kp + k * L + 2, sizeof o23);
        const I2 t01 = I2(k01 < o01) & I2(__builtin_shufflevector(pass, pass, 0, 0, 1, 1)),
                 t23 = I2(k23 < o23) & I2(__builtin_shufflevector(pass, pass, 2, 2, 3, 3));
        const U2 n01 = t01 ? k01 : o01, n23 = t23 ? k23 : o23;
        std::memcpy(kp + k * L, &n01, sizeof n01);
        std::memcpy(kp + k * L + 2, &n23, sizeof n23);
        const I4 t = __builtin_shufflevector(I4(t01), I4(t23), 0, 2, 4, 6);
        F4 oc;
        std::memcpy(&oc, cp + k * L, sizeof oc);
        const F4 nc = t ? g : oc;
        std::memcpy(cp + k * L, &nc, sizeof nc);
      }
    }
  };

  // The writer for layers [k0, k1): all of them (kAll, the range a constant where the layer loops
  // can unroll), or one per traversal for the reference.
  template <bool kAll>
  PELT_INLINE LayerWriter<kAll> writer(int k0, int k1) const {
    LayerWriter<kAll> w;
    w.k0 = kAll ? 0 : k0, w.k1 = kAll ? K_ : k1;
    // The early depth test needs "nearer than some layer", and one comparison gives it: at every
    // pixel the layers' keys grow with their thresholds. They all start from the prepass key, and
    // a fragment written to a layer passes the alpha test of every lower threshold too, so a
    // lower threshold's layer holds the minimum over a superset of keys. The layer of the
    // largest threshold holds the farthest key.
    int far = w.kb();
    for (int k = w.kb() + 1; k < w.ke(); ++k)
      if (thr_[k] > thr_[far]) far = k;
    w.keys = keys_, w.col = col_, w.L = L_, w.min_threshold = thr_min_;
    for (int k = 0; k < 8; ++k) w.thr[k] = k < K_ ? thr_[k] : 0.0f;
    w.far_keys = w.keys + size_t(far) * w.L;
    return w;
  }

  // Layers [k0, k1): every micropolygon binned to the tile, quads nearest first, then the
  // near-plane-clipped triangles.
  template <bool kAll>
  void traverse(int k0, int k1) {
    const LayerWriter<kAll> w = writer<kAll>(k0, k1);
    order_.assign(grid_.begin(tile_), grid_.end(tile_));
    std::sort(order_.begin(), order_.end(), [&](uint32_t a, uint32_t b) {
      const float za = c_.quads[a].zmin, zb = c_.quads[b].zmin;
      return za < zb || (za == zb && a < b);
    });
    for (const uint32_t qi : order_) {
      const PatternScratch::Quad& q = c_.quads[qi];
      QuadRaster qr;
      if (qr.setup(q.x, q.y, q.z, q.inv_w, q.bounds)) {
        draw_quad(w, q, qr);
        continue;
      }
      for (int half = 0; half < 2; ++half) {  // not a proper convex quad on screen: two triangles
        const int idx[3] = {0, half == 0 ? 1 : 2, half == 0 ? 2 : 3};
        int64_t x[3], y[3];
        float z[3], iw[3];
        for (int j = 0; j < 3; ++j)
          x[j] = q.x[idx[j]], y[j] = q.y[idx[j]], z[j] = q.z[idx[j]], iw[j] = q.inv_w[idx[j]];
        ScreenTriangle t;
        if (setup_fixed(c_.cam.width, c_.cam.height, x, y, z, iw, t)) draw_triangle(w, q.mp, t, half);
      }
    }
    for (const uint32_t* it = cgrid_.begin(tile_); it != cgrid_.end(tile_); ++it)
      draw_triangle(w, c_.scratch.clipped_mp[*it], c_.scratch.clipped[*it], c_.scratch.clipped_half[*it]);
  }

  // The tile's pixel index of image pixel (x, y).
  PELT_INLINE size_t at(int x, int y) const { return size_t(y - r_.y0) * tw_ + size_t(x - r_.x0); }

  // Half `half` of micropolygon mi as a screen triangle, one fragment at a time, each fetched only
  // when it passes the depth test (early depth rejection).
  template <class Writer>
  PELT_INLINE void draw_triangle(const Writer& w0, uint32_t mi, const ScreenTriangle& t, int half) const {
    const Micropolygon& m = c_.mps[mi];
    const Writer w = jitter_ > 0.0f ? w0.shifted(threshold_offset(m.id, jitter_)) : w0;
    const PatternScratch::Quad& q = c_.quads[mi];
    const Vec3 tint = kColor ? c_.tints[mi] : Vec3(1);
    const auto fetch = sampler_.prepare(m);
    const float cutoff = w.min_threshold;
    rasterize(t, r_, [&](int x, int y, float z, float b1, float b2) {
      const float u = q.u0 + q.du * (half == 0 ? b1 + b2 : b1), v = q.v0 + q.dv * (half == 0 ? b2 : b1 + b2);
      const size_t p = at(x, y);
      const uint64_t key = depth_key(z, m.id);
      if (!(key < w.far_keys[p])) return;
      float ga, a;
      fetch(u, v, cutoff, ga, a);
      w.write(p, key, tint, ga, a);
    });
  }

  // A convex quad, span by span, four pixels at a time: positions, depths, depth keys, the depth
  // test and texture coordinates in vector lanes, the fetch for the pixels that pass the test,
  // the writes per pixel (RGB) or four at a time (gray). Lanes past a span's end are computed and
  // dropped (the keys read there lie in the buffer: the next pixels, or kKeySlack).
  template <class Writer>
  PELT_INLINE void draw_quad(const Writer& w0, const PatternScratch::Quad& q, const QuadRaster& qr) const {
    const Micropolygon& m = c_.mps[q.mp];
    const Writer w = jitter_ > 0.0f ? w0.shifted(threshold_offset(m.id, jitter_)) : w0;
    const Vec3 tint = kColor ? c_.tints[q.mp] : Vec3(1);
    const auto fetch = sampler_.prepare(m);
    const I4 id = I4{} + int32_t(m.id);
    // The plane equations' steps and the crop, in all four lanes once (the same arithmetic).
    const F4 zx = F4{} + qr.zx, qx = F4{} + qr.qx, ux = F4{} + qr.ux, vx = F4{} + qr.vx;
    const F4 cu0 = F4{} + q.u0, cdu = F4{} + q.du, cv0 = F4{} + q.v0, cdv = F4{} + q.dv;
    qr.spans(
        r_, [&](int py, int xa, int xb) __attribute__((always_inline)) {
          const QuadRaster::Row row1 = qr.row(py);
          const struct {
            F4 z0, q0, u0, v0;
          } row = {F4{} + row1.z0, F4{} + row1.q0, F4{} + row1.u0, F4{} + row1.v0};
          const size_t p0 = at(xa, py);
          // The span in groups of four pixels, their centres from `cxs` (QuadRaster::Cx4Run or
          // Cx4RunFixed: the same floats).
          auto groups = [&](auto cxs) __attribute__((always_inline)) {
            const uint64_t* kf = w.far_keys + p0;
            for (int px = xa; px < xb; px += 4, kf += 4) {
              const F4 cx = cxs.next();
              const F4 z = row.z0 + zx * cx;
              U2 k01, k23, f01, f23;
              depth_keys4(z, id, k01, k23);
              std::memcpy(&f01, kf, sizeof f01);
              std::memcpy(&f23, kf + 2, sizeof f23);
              int live = lane_bits(I2(k01 < f01)) | (lane_bits(I2(k23 < f23)) << 2);
              if (xb - px < 4) live &= (1 << (xb - px)) - 1;
              if (live == 0) continue;
              const F4 iq = 1.0f / (row.q0 + qx * cx);
              const size_t p = p0 + size_t(px - xa);
              const F4 u = cu0 + cdu * ((row.u0 + ux * cx) * iq), v = cv0 + cdv * ((row.v0 + vx * cx) * iq);
              if constexpr (kColor) {
                uint64_t key[4];
                std::memcpy(key, &k01, sizeof k01);
                std::memcpy(key + 2, &k23, sizeof k23);
                fetch4_each(fetch, u, v, w.min_threshold, live,
                            [&](int i, float ga, float a) { w.write(p + i, key[i], tint, ga, a); });
              } else {
                // The samples gathered in lanes, then written four at a time.
                float ga4[4] = {0, 0, 0, 0}, a4[4] = {0, 0, 0, 0};
                int got = 0;
                fetch4_each(fetch, u, v, w.min_threshold, live, [&](int i, float ga, float a) {
                  ga4[i] = ga, a4[i] = a;
                  got |= 1 << i;
                });
                if (got == 0) continue;
                F4 ga, a;
                std::memcpy(&ga, ga4, sizeof ga);
                std::memcpy(&a, a4, sizeof a);
                w.write4(p, k01, k23, got, ga, a);
              }
            }
          };
          if (qr.fixed_cx)
            groups(qr.cx4_run_fixed(xa));
          else
            groups(qr.cx4_run(xa));
        });
  }

  // Mean of the layers that drew, coverage = the fraction that drew; the pixels no layer reaches
  // take the prepass alone.
  void resolve() const {
    for (int y = r_.y0; y < r_.y1; ++y) {
      if (!covered(y)) {
        prepass_only(y, r_.x0, r_.x1);
        continue;
      }
      prepass_only(y, r_.x0, x0_);
      prepass_only(y, x1_, r_.x1);
      resolve_row(y);
    }
  }

  // Row y over the reached columns [x0, x1).
  void resolve_row(int y) const {
    const float base = base_;
    const Image* const tint = body_tint_;
    const uint64_t* const keys = keys_;
    const float* const col = col_;
    const size_t L = L_;
    const int x0 = x0_, x1 = x1_, K = K_;
    const size_t prow = size_t(y - r_.y0) * tw_;
    int x = x0;
    if constexpr (KT > 0 && !kColor) {
      // Four pixels at a time, the same sums in the same order (a layer that did not draw adds
      // 0, which changes no sum: one that starts at +0 is never -0).
      const F4 body4 = F4{} + body_value(base, tint, x0, y, 0);
      const bool body_draws = !(base < 0);
      float* o = c_.out.pixel(x0, y);
      for (; x + 4 <= x1; x += 4, o += 8) {
        const size_t p = prow + size_t(x - r_.x0);
        F4 sum = {0, 0, 0, 0};
        I4 drew = {0, 0, 0, 0};
        for (int k = 0; k < KT; ++k) {
          I4 q01, q23;
          std::memcpy(&q01, keys + k * L + p, sizeof q01);
          std::memcpy(&q23, keys + k * L + p + 2, sizeof q23);
          const I4 lo = __builtin_shufflevector(q01, q23, 0, 2, 4, 6),
                   hi = __builtin_shufflevector(q01, q23, 1, 3, 5, 7);
          const I4 body = lo == int32_t(kBodyId);  // the body's key, or kEmpty
          const I4 drawn = body_draws ? ~(body & (hi == -1)) : ~body;
          F4 cv;
          std::memcpy(&cv, col + k * L + p, sizeof cv);
          sum += drawn ? (body ? body4 : cv) : F4{};
          drew -= drawn;
        }
        const F4 fd = __builtin_convertvector(drew, F4);
        const F4 inv = drew != 0 ? 1.0f / fd : F4{};
        const F4 g = sum * inv, a = fd / float(KT);
        const F4 lo = __builtin_shufflevector(g, a, 0, 4, 1, 5),
                 hi = __builtin_shufflevector(g, a, 2, 6, 3, 7);
        std::memcpy(o, &lo, sizeof lo);
        std::memcpy(o + 4, &hi, sizeof hi);
      }
    }
    for (; x < x1; ++x) {
      const size_t p = prow + size_t(x - r_.x0);
      float sum[3] = {0, 0, 0};
      int drew = 0;
      for (int k = 0; k < K; ++k) {
        const uint64_t key = keys[k * L + p];
        if (key == kEmpty) continue;
        if (uint32_t(key) == kBodyId) {
          if (base < 0) continue;
          for (int ch = 0; ch < C; ++ch) sum[ch] += body_value(base, tint, x, y, ch);
        } else {
          for (int ch = 0; ch < C; ++ch) sum[ch] += col[(k * L + p) * C + ch];
        }
        ++drew;
      }
      float* o = c_.out.pixel(x, y);
      const float inv = drew ? 1.0f / float(drew) : 0.0f;
      for (int ch = 0; ch < C; ++ch) o[ch] = sum[ch] * inv;
      o[C] = float(drew) / float(K);
    }
  }

 private:
  const PatternTileContext& c_;
  const Sampler& sampler_;
  const int tile_, K_;
  const size_t L_;
  const TileGrid &grid_, &cgrid_;
  const PixelRect r_;
  const int tw_;
  const float base_;
  const DepthImage* prepass_;
  const int zs_;  // the depth images' pixels are one float apart (zs == 1)
  const Image* body_tint_;
  uint64_t* const keys_;
  float* const col_;
  std::vector<uint32_t>& order_;
  float thr_[8] = {};
  float thr_min_ = 1e30f;
  float jitter_ = 0.0f;  // PatternParams::threshold_jitter
  uint64_t rows_ = 0;    // bit j: row r.y0 + j is reached (tiles of at most 64 rows)
  int x0_ = 0, x1_ = 0;
};

// Stage 1 of the pass: m's corners to screen space as a quad (cropped to the sampler's support
// at `cutoff`); false for one that crosses the near plane or the guard band, which goes to the
// clipped list instead (bounds empty either way when it does not become a quad).
template <PatternSampler Sampler>
bool project_quad(const Camera& cam, const Micropolygon& m, const Sampler& sampler, float cutoff,
                  PatternScratch::Quad& q) {
  const int W = cam.width, H = cam.height;
  const UnitTexture::UvBox box = support_of(sampler, m, cutoff);
  q.u0 = box.u0, q.du = box.u1 - box.u0, q.v0 = box.v0, q.dv = box.v1 - box.v0;
  if (!(q.du > 0.0f && q.dv > 0.0f)) {  // nothing of it can pass the alpha test
    q.bounds = PixelRect{};
    return true;
  }
  Vec3 corner[4];
  cropped_corners(m, box, corner);
  Vec4 c[4];
  for (int k = 0; k < 4; ++k) c[k] = cam.to_clip(corner[k]);
  if (!inside_guard_band(c[0], c[1], c[2]) || !inside_guard_band(c[0], c[2], c[3])) {
    q.bounds = PixelRect{};
    return false;
  }
  int64_t minx = std::numeric_limits<int64_t>::max(), maxx = std::numeric_limits<int64_t>::min();
  int64_t miny = minx, maxy = maxx;
  for (int k = 0; k < 4; ++k) {
    const Vec3 s = cam.clip_to_screen(c[k]);
    const int64_t x = snap(s.x), y = snap(s.y);
    q.x[k] = int32_t(x), q.y[k] = int32_t(y), q.z[k] = s.z, q.inv_w[k] = 1.0f / c[k].w;
    minx = std::min(minx, x), maxx = std::max(maxx, x), miny = std::min(miny, y), maxy = std::max(maxy, y);
  }
  q.zmin = std::min(std::min(q.z[0], q.z[1]), std::min(q.z[2], q.z[3]));
  auto lo = [](int64_t v) { return int((v - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits); };
  auto hi = [](int64_t v) { return int(((v - kSubpixel / 2) >> kSubpixelBits) + 1); };
  q.bounds = {std::max(0, lo(minx)), std::max(0, lo(miny)), std::min(W, hi(maxx)), std::min(H, hi(maxy))};
  return true;
}

// Stage 1b: the micropolygons project_quad() refused, as near-plane-clipped screen triangles
// (two halves each) in scratch.clipped, with their micropolygon and half.
inline void clip_crossing(const Camera& cam, const std::vector<Micropolygon>& mps, PatternScratch& scratch) {
  scratch.clipped.clear(), scratch.clipped_mp.clear(), scratch.clipped_half.clear();
  for (size_t i = 0; i < mps.size(); ++i) {
    if (!scratch.needs_clip[i]) continue;
    const PatternScratch::Quad& q = scratch.quads[i];
    Vec3 corner[4];
    cropped_corners(mps[i], {q.u0, q.u0 + q.du, q.v0, q.v0 + q.dv}, corner);
    for (int half = 0; half < 2; ++half) {
      const int a = 0, b = half == 0 ? 1 : 2, c = half == 0 ? 2 : 3;
      const size_t before = scratch.clipped.size();
      setup_triangle(cam, cam.to_clip(corner[a]), cam.to_clip(corner[b]), cam.to_clip(corner[c]),
                     scratch.clipped);
      for (size_t k = before; k < scratch.clipped.size(); ++k) {
        scratch.clipped_mp.push_back(uint32_t(i));
        scratch.clipped_half.push_back(uint8_t(half));
      }
    }
  }
}

// Stage 3: every tile in parallel, each thread with its own layer buffers; K and the colour mode
// known at compile time for the common cases.
template <PatternSampler Sampler>
void draw_tiles(const PatternTileContext& ctx, const Sampler& sampler, int K, bool color) {
  const int T = ctx.settings.tile_size;
  auto run = [&]<int KT, bool kColor>() {
    parallel_for(size_t(ctx.scratch.grid.tile_count()), 1, [&](size_t tb, size_t te) {
      thread_local std::vector<uint64_t> keys;
      thread_local std::vector<float> col;
      thread_local std::vector<uint32_t> order;
      keys.resize(size_t(T) * T * K + kKeySlack);
      col.resize(size_t(T) * T * K * (kColor ? 3 : 1) + kKeySlack);  // write4's lanes past the end
      for (size_t tile = tb; tile < te; ++tile)
        PatternTile<KT, kColor, Sampler>(ctx, sampler, int(tile), K, keys.data(), col.data(), order).run();
    });
  };
  if (color) {
    if (K == 3)
      run.template operator()<3, true>();
    else if (K == 5)
      run.template operator()<5, true>();
    else
      run.template operator()<0, true>();
    return;
  }
  switch (K) {
    case 1:
      run.template operator()<1, false>();
      break;
    case 2:
      run.template operator()<2, false>();
      break;
    case 3:
      run.template operator()<3, false>();
      break;
    case 4:
      run.template operator()<4, false>();
      break;
    case 5:
      run.template operator()<5, false>();
      break;
    default:
      run.template operator()<0, false>();
      break;
  }
}

}  // namespace pattern_detail

// Draws `mps` into `out` (gray + coverage, or RGB + coverage when `tints` is given: one linear
// RGB per micropolygon). `prepass` may be null. With tints, the body between strands takes
// `body_tint` (an RGBA image, e.g. the surface layer) times the base gray, when given. With
// `local` (started for this image, gray only, its block dividing the tile size) every tile adds
// its blocks to it, and it is finished.
template <PatternSampler Sampler>
PatternStats pattern_pass(const Camera& cam, const std::vector<Micropolygon>& mps, const Sampler& sampler,
                          const Vec3* tints, const DepthImage* prepass, const PatternParams& settings,
                          PatternScratch& scratch, Image& out, const Image* body_tint = nullptr,
                          LocalMean* local = nullptr) {
  using namespace pattern_detail;
  const int W = cam.width, H = cam.height;
  const int K = int(settings.thresholds.size());
  PELT_CHECK(K >= 1 && size_t(K) <= kMaxThresholds) << K;
  PatternStats stats;

  // 1. Corners to screen space; near-plane crossings go to the clipped list.
  scratch.quads.resize(mps.size());
  scratch.needs_clip.assign(mps.size(), 0);
  parallel_for(mps.size(), 2048, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      scratch.quads[i].mp = uint32_t(i);
      // Cropped for the micropolygon's own smallest threshold (its jitter lowers it): the
      // fragments outside fail every one of its alpha tests.
      const float cutoff = settings.smallest_threshold(mps[i].id);
      if (!project_quad(cam, mps[i], sampler, cutoff, scratch.quads[i])) scratch.needs_clip[i] = 1;
    }
  });
  clip_crossing(cam, mps, scratch);
  stats.quads = mps.size();
  stats.clipped_triangles = scratch.clipped.size();

  // 2. Binning.
  scratch.grid.reset(W, H, settings.tile_size);
  scratch.grid.bin(scratch.quads.size(), [&](size_t i) { return scratch.quads[i].bounds; });
  scratch.clipped_grid.reset(W, H, settings.tile_size);
  scratch.clipped_grid.bin(scratch.clipped.size(), [&](size_t i) { return scratch.clipped[i].bounds; });
  stats.bin_entries = scratch.grid.total_entries() + scratch.clipped_grid.total_entries();

  // 3. Tiles in parallel.
  out.reshape(W, H, tints != nullptr ? 4 : 2);  // every tile writes all its pixels
  PELT_CHECK(!local || (settings.tile_size % local->block() == 0 && tints == nullptr));
  const PatternTileContext ctx{cam,     mps,      scratch.quads, scratch, tints,
                               prepass, settings, body_tint,     out,     local};
  draw_tiles(ctx, sampler, K, tints != nullptr);
  if (local) local->finish();
  return stats;
}

}  // namespace pelt
