#pragma once
// The pattern pass's implementation, templated on the texture sampler so the per-fragment fetch
// inlines. A Sampler provides
//   void fetch(const Micropolygon& m, float u, float v, float& gray, float& alpha) const;
// (u, v in [0, 1], v = 0 at the root end; the mip level is m.lod). See pattern_pass.h for what
// the pass computes.

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/render/pattern_pass.h>

#include <algorithm>
#include <bit>
#include <limits>

namespace pelt {

namespace pattern_detail {

inline constexpr uint64_t kEmpty = ~uint64_t(0);
inline constexpr uint32_t kBodyId = 0xffffffffu;

inline uint64_t depth_key(float z, uint32_t id) {
  return (uint64_t(std::bit_cast<uint32_t>(std::max(z, 0.0f))) << 32) | id;
}

template <bool kColor>
struct TileBuffers {
  std::vector<uint64_t> keys;  // [pixel][layer]
  std::vector<float> color;    // [pixel][layer][1 or 3]
};

}  // namespace pattern_detail

// Draws `mps` into `out` (gray + coverage, or RGB + coverage when `tints` is given: one linear
// RGB per micropolygon). `prepass` may be null. With tints, the body between strands takes
// `body_tint` (an RGBA image, e.g. the surface layer) times the base gray, when given.
template <class Sampler>
PatternStats pattern_pass(const Camera& cam, const std::vector<Micropolygon>& mps, const Sampler& sampler,
                          const Vec3* tints, const DepthImage* prepass, const PatternSettings& settings,
                          PatternScratch& scratch, Image& out, const Image* body_tint = nullptr) {
  using namespace pattern_detail;
  const int W = cam.width, H = cam.height;
  const int K = int(settings.thresholds.size());
  PELT_CHECK(K >= 1 && K <= 8) << K;
  const bool color = tints != nullptr;
  const int C = color ? 3 : 1;
  PatternStats stats;

  // 1. Corners to screen space; near-plane crossings go to the clipped list.
  auto& quads = scratch.quads;
  quads.resize(mps.size());
  std::vector<uint8_t> needs_clip(mps.size(), 0);
  parallel_for(mps.size(), 2048, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Micropolygon& m = mps[i];
      PatternScratch::Quad& q = quads[i];
      q.mp = uint32_t(i);
      Vec4 c[4];
      for (int k = 0; k < 4; ++k) c[k] = cam.to_clip(m.corner[k]);
      if (!inside_guard_band(c[0], c[1], c[2]) || !inside_guard_band(c[0], c[2], c[3])) {
        needs_clip[i] = 1;
        q.bounds = PixelRect{};
        continue;
      }
      int64_t minx = std::numeric_limits<int64_t>::max(), maxx = std::numeric_limits<int64_t>::min();
      int64_t miny = minx, maxy = maxx;
      for (int k = 0; k < 4; ++k) {
        const Vec3 s = cam.clip_to_screen(c[k]);
        const int64_t x = snap(s.x), y = snap(s.y);
        q.x[k] = int32_t(x), q.y[k] = int32_t(y), q.z[k] = s.z, q.inv_w[k] = 1.0f / c[k].w;
        minx = std::min(minx, x), maxx = std::max(maxx, x), miny = std::min(miny, y),
        maxy = std::max(maxy, y);
      }
      auto lo = [](int64_t v) { return int((v - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits); };
      auto hi = [](int64_t v) { return int(((v - kSubpixel / 2) >> kSubpixelBits) + 1); };
      q.bounds = {std::max(0, lo(minx)), std::max(0, lo(miny)), std::min(W, hi(maxx)), std::min(H, hi(maxy))};
    }
  });
  scratch.clipped.clear(), scratch.clipped_mp.clear(), scratch.clipped_half.clear();
  for (size_t i = 0; i < mps.size(); ++i) {
    if (!needs_clip[i]) continue;
    const Micropolygon& m = mps[i];
    for (int half = 0; half < 2; ++half) {
      const int a = 0, b = half == 0 ? 1 : 2, c = half == 0 ? 2 : 3;
      const size_t before = scratch.clipped.size();
      setup_triangle(cam, cam.to_clip(m.corner[a]), cam.to_clip(m.corner[b]), cam.to_clip(m.corner[c]),
                     scratch.clipped);
      for (size_t k = before; k < scratch.clipped.size(); ++k) {
        scratch.clipped_mp.push_back(uint32_t(i));
        scratch.clipped_half.push_back(uint8_t(half));
      }
    }
  }
  stats.quads = mps.size();
  stats.clipped_triangles = scratch.clipped.size();

  // 2. Binning.
  scratch.grid.reset(W, H, settings.tile_size);
  scratch.grid.bin(quads.size(), [&](size_t i) { return quads[i].bounds; });
  scratch.clipped_grid.reset(W, H, settings.tile_size);
  scratch.clipped_grid.bin(scratch.clipped.size(), [&](size_t i) { return scratch.clipped[i].bounds; });
  stats.bin_entries = scratch.grid.total_entries() + scratch.clipped_grid.total_entries();

  // 3. Tiles in parallel.
  out = Image(W, H, color ? 4 : 2);
  const float base = settings.base_gray;
  const TileGrid& grid = scratch.grid;
  float thr[8];
  for (int k = 0; k < K; ++k) thr[k] = settings.thresholds[size_t(k)];
  const int T = settings.tile_size;

  parallel_for(size_t(grid.tile_count()), 1, [&](size_t tb, size_t te) {
    std::vector<uint64_t> keys(size_t(T) * T * K);
    std::vector<float> col(size_t(T) * T * K * C);
    for (size_t tile = tb; tile < te; ++tile) {
      const PixelRect r = grid.tile_rect(int(tile));
      const int tw = r.x1 - r.x0;
      const bool empty_tile = grid.begin(int(tile)) == grid.end(int(tile)) &&
                              scratch.clipped_grid.begin(int(tile)) == scratch.clipped_grid.end(int(tile));
      if (empty_tile) {
        // No micropolygon touches this tile: the body (where the prepass drew it) or nothing.
        for (int y = r.y0; y < r.y1; ++y) {
          for (int x = r.x0; x < r.x1; ++x) {
            const bool body = prepass && base >= 0 && std::isfinite(prepass->at(x, y, 0));
            float* o = out.pixel(x, y);
            for (int c = 0; c < C; ++c)
              o[c] = body ? base * (color && body_tint ? body_tint->at(x, y, c) : 1.0f) : 0.0f;
            o[C] = body ? 1.0f : 0.0f;
          }
        }
        continue;
      }
      // Initialise every layer from the depth prepass.
      for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
          const size_t p = size_t(y - r.y0) * tw + (x - r.x0);
          const float z = prepass ? prepass->at(x, y, 0) : std::numeric_limits<float>::infinity();
          const uint64_t key = std::isfinite(z) ? depth_key(z, kBodyId) : kEmpty;
          for (int k = 0; k < K; ++k) {
            keys[p * K + k] = key;
            for (int c = 0; c < C; ++c)
              col[(p * K + k) * C + c] = base * (color && body_tint ? body_tint->at(x, y, c) : 1.0f);
          }
        }
      }
      // Layers [k0, k1) in one traversal: all of them, or one per traversal for the reference.
      auto traverse = [&](int k0, int k1) {
        // One fragment of micropolygon m at (x, y), depth z, texture (u, v).
        auto fragment = [&](const Micropolygon& m, const Vec3& tint, int x, int y, float z, float u,
                            float v) {
          const uint64_t key = depth_key(z, m.id);
          uint64_t* kp = keys.data() + (size_t(y - r.y0) * tw + (x - r.x0)) * K;
          bool any = false;
          for (int k = k0; k < k1; ++k) any |= key < kp[k];
          if (!any) return;  // early depth rejection: no texture fetch
          float g, a;
          sampler.fetch(m, u, v, g, a);
          float* cp = col.data() + (size_t(y - r.y0) * tw + (x - r.x0)) * K * C;
          for (int k = k0; k < k1; ++k) {
            if (a >= thr[k] && key < kp[k]) {
              kp[k] = key;
              if (color) {
                cp[k * 3 + 0] = g * tint.x, cp[k * 3 + 1] = g * tint.y, cp[k * 3 + 2] = g * tint.z;
              } else {
                cp[k] = g;
              }
            }
          }
        };
        auto shade = [&](const Micropolygon& m, uint32_t id, const ScreenTriangle& t, int half) {
          const Vec3 tint = color ? tints[id] : Vec3(1);
          rasterize(t, r, [&](int x, int y, float z, float b1, float b2) {
            fragment(m, tint, x, y, z, half == 0 ? b1 + b2 : b1, half == 0 ? b2 : b1 + b2);
          });
        };
        for (const uint32_t* it = grid.begin(int(tile)); it != grid.end(int(tile)); ++it) {
          const PatternScratch::Quad& q = quads[*it];
          const Micropolygon& m = mps[q.mp];
          const Vec3 tint = color ? tints[q.mp] : Vec3(1);
          if (rasterize_quad(
                  q.x, q.y, q.z, q.inv_w, q.bounds, r,
                  [&](int x, int y, float z, float u, float v) { fragment(m, tint, x, y, z, u, v); })) {
            continue;
          }
          for (int half = 0; half < 2; ++half) {  // not a proper convex quad on screen: two triangles
            const int idx[3] = {0, half == 0 ? 1 : 2, half == 0 ? 2 : 3};
            int64_t x[3], y[3];
            float z[3], iw[3];
            for (int j = 0; j < 3; ++j)
              x[j] = q.x[idx[j]], y[j] = q.y[idx[j]], z[j] = q.z[idx[j]], iw[j] = q.inv_w[idx[j]];
            ScreenTriangle t;
            if (setup_fixed(W, H, x, y, z, iw, t)) shade(m, q.mp, t, half);
          }
        }
        for (const uint32_t* it = scratch.clipped_grid.begin(int(tile));
             it != scratch.clipped_grid.end(int(tile)); ++it) {
          const uint32_t mi = scratch.clipped_mp[*it];
          shade(mps[mi], mi, scratch.clipped[*it], scratch.clipped_half[*it]);
        }
      };
      if (settings.single_traversal) {
        traverse(0, K);
      } else {
        for (int k = 0; k < K; ++k) traverse(k, k + 1);
      }
      // Resolve: mean of the layers that drew, coverage = fraction that drew.
      for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
          const size_t p = size_t(y - r.y0) * tw + (x - r.x0);
          float sum[3] = {0, 0, 0};
          int drew = 0;
          for (int k = 0; k < K; ++k) {
            const uint64_t key = keys[p * K + k];
            if (key == kEmpty || (uint32_t(key) == kBodyId && base < 0)) continue;
            ++drew;
            for (int c = 0; c < C; ++c) sum[c] += col[(p * K + k) * C + c];
          }
          float* o = out.pixel(x, y);
          const float inv = drew ? 1.0f / float(drew) : 0.0f;
          if (color) {
            o[0] = sum[0] * inv, o[1] = sum[1] * inv, o[2] = sum[2] * inv, o[3] = float(drew) / float(K);
          } else {
            o[0] = sum[0] * inv, o[1] = float(drew) / float(K);
          }
        }
      }
    }
  });
  return stats;
}

}  // namespace pelt
