#include <pelt/render/composite.h>

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/core/simd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

namespace pelt {
namespace {

void over(float* o, const Vec3& c, float cov, const Vec4& bg) {
  const float a = cov + (1 - cov) * bg.w;
  if (a <= 0) {
    o[0] = o[1] = o[2] = o[3] = 0;
    return;
  }
  const Vec3 rgb = (cov * c + (1 - cov) * bg.w * Vec3(bg)) / a;
  o[0] = rgb.x, o[1] = rgb.y, o[2] = rgb.z, o[3] = a;
}

// For a pixel the pattern covers where the surface was not drawn: the mean colour of the drawn
// surface pixels at the smallest chessboard distance (up to `radius`), searched ring by ring;
// false when there is none. Only such pixels search (a thin band around the silhouette).
// The search starts at ring `first`, for a caller that knows the rings inside it to be empty;
// `found` gets the ring it stopped at (radius + 1 when none).
bool fill_colour(const Image& surface, int x, int y, int radius, int first, int& found, Vec3& out) {
  const int W = surface.width(), H = surface.height();
  for (int d = first; d <= radius; ++d) {
    // The ring's pixels in one order (top and bottom rows column by column, then the sides), each
    // drawn one's RGBA added in vector lanes: the same sums, in the same order, as adding its
    // RGB. A ring inside the image is read without the bounds tests.
    F4 sum = {0, 0, 0, 0};
    int n = 0;
    auto add = [&](const float* p) {
      if (p[3] <= 0) return;
      sum += load4(p);
      ++n;
    };
    if (x - d >= 0 && y - d >= 0 && x + d < W && y + d < H) {
      const float* top = surface.pixel(x - d, y - d);
      const float* bottom = surface.pixel(x - d, y + d);
      for (int k = 0; k <= 2 * d; ++k) add(top + 4 * k), add(bottom + 4 * k);
      const float* left = surface.pixel(x - d, y - d + 1);
      const size_t row = size_t(W) * 4;
      for (int k = 0; k <= 2 * d - 2; ++k, left += row) add(left), add(left + 8 * d);
    } else {
      auto take = [&](int xx, int yy) {
        if (xx >= 0 && yy >= 0 && xx < W && yy < H) add(surface.pixel(xx, yy));
      };
      for (int k = -d; k <= d; ++k) take(x + k, y - d), take(x + k, y + d);
      for (int k = -d + 1; k <= d - 1; ++k) take(x - d, y + k), take(x + d, y + k);
    }
    if (n) {
      out = Vec3(sum[0] / float(n), sum[1] / float(n), sum[2] / float(n));
      found = d;
      return true;
    }
  }
  found = radius + 1;
  return false;
}

// One row of composite_per_pixel, for a pattern of PC channels over an opaque background or not:
// the common case (gray pattern, opaque background) then compiles to a tight loop with the
// background in registers.
template <int PC, bool kOpaque, bool kLocal = false>
void composite_row(const Image& surface, const Image& pattern, const Vec4& background, Image& out, int y,
                   int fill_radius, const LocalMean* local = nullptr) {
  thread_local std::vector<float> factors;  // row y's, per block column (LocalMean::row_factors)
  if constexpr (kLocal) local->row_factors(y, factors);
  const float* p = pattern.pixel(0, y);
  const float* c = surface.pixel(0, y);
  float* o = out.pixel(0, y);
  // Over an opaque background, each pixel is one vector operation on its RGBA lanes (lane 3, the
  // alpha, set to 1 afterwards): cov * (surface * gray) + (1 - cov) * background, lane by lane
  // the scalar arithmetic.
  const F4 bg = {background.x, background.y, background.z, 1.0f};
  const I4 alpha_lane = kLanes == 3;
  // The last pixel of the row that searched for a fill colour, and the ring it stopped at: a
  // drawn pixel at chessboard distance d from its right neighbour is within d + 1 of it, so the
  // neighbour's rings before that one less one are empty, and its search starts there (the same
  // rings, the same sums).
  int fill_x = -2, fill_d = 1;
  // Pixel x (p, c, o at its pattern, surface and output pixel).
  auto one = [&](int px, const float* pp, const float* cp, float* op) __attribute__((always_inline)) {
    const float cov = pp[PC - 1];
    if (kOpaque && cov <= 0) {  // no pattern: the background (most of a frame's pixels)
      store4(op, bg);
      return;
    }
    F4 s = load4(cp);  // the surface colour (its alpha lane is not used)
    if (fill_radius > 0 && cp[3] <= 0 && cov > 0) {
      Vec3 f(s[0], s[1], s[2]);
      const int first = px == fill_x + 1 ? std::max(1, fill_d - 1) : 1;
      fill_colour(surface, px, y, fill_radius, first, fill_d, f);
      fill_x = px;
      s = F4{f.x, f.y, f.z, 0.0f};
    }
    float gray = pp[0];
    if constexpr (kLocal) {
      // The pattern is ours to change (composite_per_pixel's `pattern` in place).
      gray *= local->factor_at(px, factors);
      const_cast<float*>(pp)[0] = gray;
    }
    const F4 col = s * (PC >= 3 ? load4(pp) : F4{} + gray);
    if (kOpaque)
      store4(op, alpha_lane ? 1.0f : cov * col + (1 - cov) * bg);
    else
      over(op, Vec3(col[0], col[1], col[2]), cov, background);
  };
  int x = 0;
  const int w = out.width();
  if constexpr (kOpaque && PC == 2) {
    // Four pixels at a time: where none has pattern (cov <= 0, the same test), the background
    // in all four; otherwise each pixel as above.
    for (; x + 4 <= w; x += 4, p += 4 * PC, c += 16, o += 16) {
      const F4 p01 = load4(p), p23 = load4(p + 4);
      if (lane_bits(__builtin_shufflevector(p01, p23, 1, 3, 5, 7) <= 0.0f) == 15) {
        store4(o, bg), store4(o + 4, bg), store4(o + 8, bg), store4(o + 12, bg);
        continue;
      }
      for (int k = 0; k < 4; ++k) one(x + k, p + k * PC, c + 4 * k, o + 4 * k);
    }
  }
  for (; x < w; ++x, p += PC, c += 4, o += 4) one(x, p, c, o);
}

}  // namespace

LocalMean::Tap LocalMean::tap(int i, int block, int blocks) {
  // Block k's centre lies at pixel coordinate (k + 0.5) * block (pixel centres at i + 0.5).
  const float t = (float(i) + 0.5f) / float(block) - 0.5f;
  if (!(t > 0.0f)) return {0, 0, 0.0f};
  const int k = int(t);
  if (k >= blocks - 1) return {blocks - 1, blocks - 1, 0.0f};
  return {k, k + 1, t - float(k)};
}

void LocalMean::start(int width, int height, int block) {
  PELT_CHECK(block >= 1) << block;
  block_ = block;
  bw_ = (width + block - 1) / block, bh_ = (height + block - 1) / block;
  means_.assign(size_t(bw_) * size_t(bh_), Vec2(0.0f));
  factor_.assign(means_.size(), 1.0f);
  if (tx_width_ != width || tx_block_ != block) {  // the column taps, kept while the size holds
    tx_.resize(size_t(width));
    for (int x = 0; x < width; ++x) tx_[size_t(x)] = tap(x, block, bw_);
    tx_width_ = width, tx_block_ = block;
  }
}

void LocalMean::add_region(const Image& pattern, int rx0, int ry0, int rx1, int ry1) {
  const int W = pattern.width(), H = pattern.height(), n = block_;
  for (int by = ry0 / n; by * n < ry1; ++by)
    for (int bx = rx0 / n; bx * n < rx1; ++bx) {
      const int x0 = bx * n, x1 = std::min(W, x0 + n), y0 = by * n, y1 = std::min(H, y0 + n);
      // Two pixels (gray, coverage, gray, coverage) a vector: gray x coverage in lanes 0 and 2
      // of `ga`, coverage in lanes 1 and 3 of `a`.
      F4 ga = {0, 0, 0, 0}, a = {0, 0, 0, 0};
      float tail_ga = 0.0f, tail_a = 0.0f;
      for (int y = y0; y < y1; ++y) {
        const float* p = pattern.pixel(x0, y);
        int x = x0;
        for (; x + 2 <= x1; x += 2, p += 4) {
          const F4 v = load4(p);
          ga += v * __builtin_shufflevector(v, v, 1, 1, 3, 3);
          a += v;
        }
        for (; x < x1; ++x, p += 2) tail_ga += p[0] * p[1], tail_a += p[1];
      }
      const float count = float((x1 - x0) * (y1 - y0));
      means_[size_t(by) * size_t(bw_) + size_t(bx)] =
          Vec2((ga[0] + ga[2] + tail_ga) / count, (a[1] + a[3] + tail_a) / count);
    }
}

void LocalMean::finish() {
  for (size_t i = 0; i < means_.size(); ++i) {
    const Vec2 m = means_[i];
    // A block where the pattern covers nothing keeps the factor 1.
    factor_[i] = m.x > 0.0f && m.y > 0.0f ? m.y / m.x : 1.0f;
  }
}

void LocalMean::build(const Image& pattern, int block) {
  PELT_CHECK(pattern.channels() == 2) << pattern.channels();
  start(pattern.width(), pattern.height(), block);
  const int rows = std::max(1, 16 / block) * block;  // whole blocks a task
  parallel_for(size_t((pattern.height() + rows - 1) / rows), 1, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b)
      add_region(pattern, 0, int(b) * rows, pattern.width(), std::min(pattern.height(), int(b + 1) * rows));
  });
  finish();
}

void LocalMean::row_factors(int y, std::vector<float>& out) const {
  const Tap t = tap(y, block_, bh_);
  out.resize(size_t(bw_) + 1);
  for (int bx = 0; bx < bw_; ++bx) {
    const float a = factor_[size_t(t.i0) * size_t(bw_) + size_t(bx)],
                b = factor_[size_t(t.i1) * size_t(bw_) + size_t(bx)];
    out[size_t(bx)] = a + t.f * (b - a);
  }
  out[size_t(bw_)] = out[size_t(bw_) - 1];  // read with weight 0 past the last block
}

void LocalMean::apply(Image& pattern) const {
  PELT_CHECK(pattern.channels() == 2 && (pattern.width() + block_ - 1) / block_ == bw_ &&
             (pattern.height() + block_ - 1) / block_ == bh_);
  parallel_for(size_t(pattern.height()), 16, [&](size_t yb, size_t ye) {
    std::vector<float> row;
    for (int y = int(yb); y < int(ye); ++y) {
      row_factors(y, row);
      float* p = pattern.pixel(0, y);
      for (int x = 0; x < pattern.width(); ++x, p += 2)
        if (p[1] > 0.0f) p[0] *= factor_at(x, row);
    }
  });
}

float LocalMean::factor(int x, int y) const {
  // The arithmetic of composite_row: along the column first (row_factors()), then along the row.
  const Tap tx = tap(x, block_, bw_), ty = tap(y, block_, bh_);
  auto column = [&](int bx) {
    const float a = factor_[size_t(ty.i0) * size_t(bw_) + size_t(bx)],
                b = factor_[size_t(ty.i1) * size_t(bw_) + size_t(bx)];
    return a + ty.f * (b - a);
  };
  const float c0 = column(tx.i0), c1 = column(tx.i0 + (tx.i1 > tx.i0 ? 1 : 0));
  return c0 + tx.f * (c1 - c0);
}

void composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background, Image& out,
                         int fill_radius) {
  out.reshape(pattern.width(), pattern.height(), 4);
  PELT_CHECK(pattern.channels() == 2 || pattern.channels() == 4) << pattern.channels();
  const bool opaque = background.w == 1.0f;  // the common case: alpha 1, no division
  auto row = pattern.channels() == 2 ? (opaque ? composite_row<2, true> : composite_row<2, false>)
                                     : (opaque ? composite_row<4, true> : composite_row<4, false>);
  parallel_for(size_t(out.height()), 16, [&](size_t yb, size_t ye) {
    for (int y = int(yb); y < int(ye); ++y) row(surface, pattern, background, out, y, fill_radius, nullptr);
  });
}

int local_mean_block_for(const Camera& cam, const Bounds& bounds, float height, float fraction) {
  if (!(fraction > 0.0f)) return 0;
  const Camera::PixelSize ps = cam.pixel_size();
  const float depth =
      cam.orthographic() ? 1.0f : std::max(glm::dot(bounds.center() - cam.eye, cam.forward), cam.near_plane);
  const float px = fraction * height / std::max(ps.at(depth), 1e-12f);
  if (!(px >= 1.5f)) return 0;
  if (!(px < 64.0f)) return 64;
  return 1 << int(std::lround(std::log2(px)));
}

int fill_radius_for(const Camera& cam, const Bounds& bounds, float height, int max_radius) {
  const Camera::PixelSize ps = cam.pixel_size();
  float depth = 1.0f;
  if (!cam.orthographic()) {
    // The nearest point of the box, fur included, along the view direction (not closer than the
    // near plane: the eye may be inside the box).
    depth = std::numeric_limits<float>::max();
    for (int k = 0; k < 8; ++k) {
      const Vec3 c((k & 1) ? bounds.max.x + height : bounds.min.x - height,
                   (k & 2) ? bounds.max.y + height : bounds.min.y - height,
                   (k & 4) ? bounds.max.z + height : bounds.min.z - height);
      depth = std::min(depth, glm::dot(c - cam.eye, cam.forward));
    }
    depth = std::max(depth, cam.near_plane);
  }
  const float px = height / std::max(ps.at(depth), 1e-12f);
  if (!(px < float(max_radius))) return max_radius;
  return std::max(8, int(std::ceil(px)) + 1);
}

void composite_per_pixel(const Image& surface, Image& pattern, const LocalMean& local, const Vec4& background,
                         Image& out, int fill_radius) {
  if (pattern.channels() != 2) return composite_per_pixel(surface, pattern, background, out, fill_radius);
  PELT_CHECK(local.blocks_x() == (pattern.width() + local.block() - 1) / local.block() &&
             local.blocks_y() == (pattern.height() + local.block() - 1) / local.block());
  out.reshape(pattern.width(), pattern.height(), 4);
  auto row = background.w == 1.0f ? composite_row<2, true, true> : composite_row<2, false, true>;
  parallel_for(size_t(out.height()), 16, [&](size_t yb, size_t ye) {
    for (int y = int(yb); y < int(ye); ++y) row(surface, pattern, background, out, y, fill_radius, &local);
  });
}

Image composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background,
                          int fill_radius) {
  Image out;
  composite_per_pixel(surface, pattern, background, out, fill_radius);
  return out;
}

void composite_over(const Image& pattern, const Vec4& background, Image& out) {
  out.reshape(pattern.width(), pattern.height(), 4);
  const int pc = pattern.channels();
  parallel_for(size_t(out.height()), 16, [&](size_t yb, size_t ye) {
    for (int y = int(yb); y < int(ye); ++y)
      for (int x = 0; x < out.width(); ++x) {
        const float* p = pattern.pixel(x, y);
        over(out.pixel(x, y), pc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]), p[pc - 1], background);
      }
  });
}

Image composite_over(const Image& pattern, const Vec4& background) {
  Image out;
  composite_over(pattern, background, out);
  return out;
}

std::vector<Vec3> per_image_tints(const Camera& cam, const std::vector<Micropolygon>& mps,
                                  const SurfaceLayer& surface, const SurfaceShader& shader,
                                  const std::vector<ShadePoint>& points_shade, float depth_tolerance,
                                  size_t* computed_at_point) {
  std::vector<Vec3> tints(mps.size());
  std::atomic<size_t> computed{0};
  parallel_for(mps.size(), 1024, [&](size_t b, size_t e) {
    size_t local = 0;
    for (size_t i = b; i < e; ++i) {
      const Micropolygon& m = mps[i];
      const Vec4 c = cam.to_clip(m.point);
      bool found = false;
      if (c.w > 0) {
        const Vec3 s = cam.clip_to_screen(c);
        const int x = int(std::floor(s.x)), y = int(std::floor(s.y));
        if (x >= 0 && y >= 0 && x < cam.width && y < cam.height && surface.color.at(x, y, 3) > 0) {
          // Visible there when the layer's depth at that pixel is the point's own (to a tolerance
          // on the linear distance, since NDC depth is not linear under perspective).
          const float zl = surface.depth.at(x, y, 0);
          auto linear = [&](float z) {
            const float n = cam.near_plane, f = cam.far_plane;
            if (cam.orthographic()) return n + z * (f - n);
            const float zn = 2 * z - 1;
            return 2 * n * f / (f + n - zn * (f - n));
          };
          const float dl = linear(zl), dp = linear(s.z);
          if (std::abs(dl - dp) <= depth_tolerance) {
            const float* px = surface.color.pixel(x, y);
            tints[i] = Vec3(px[0], px[1], px[2]);
            found = true;
          }
        }
      }
      if (!found) {
        const ShadePoint& sp = points_shade[m.id];
        tints[i] = shader.shade(sp, cam.view_vector(sp.p));
        ++local;
      }
    }
    computed += local;
  });
  if (computed_at_point) *computed_at_point = computed;
  return tints;
}

}  // namespace pelt
