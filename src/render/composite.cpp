#include <pelt/render/composite.h>

#include <pelt/core/parallel.h>

#include <atomic>
#include <limits>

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

// Fills pixels with alpha 0 from the nearest pixel with alpha 1 within `radius` (chessboard
// distance), by repeated one-pixel dilation. Only pixels where `need` is set are filled.
Image fill_surface(const Image& surface, const Image& pattern, int radius) {
  Image s = surface;
  const int W = s.width(), H = s.height();
  std::vector<uint8_t> known(size_t(W) * H), next;
  bool any_needed = false;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      known[size_t(y) * W + x] = s.at(x, y, 3) > 0;
      any_needed |= !known[size_t(y) * W + x] && pattern.at(x, y, pattern.channels() - 1) > 0;
    }
  if (!any_needed) return s;
  for (int it = 0; it < radius; ++it) {
    next = known;
    Image src = s;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (known[size_t(y) * W + x]) continue;
        Vec3 sum(0);
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= W || yy >= H || !known[size_t(yy) * W + xx]) continue;
            const float* p = src.pixel(xx, yy);
            sum += Vec3(p[0], p[1], p[2]);
            ++n;
          }
        if (n) {
          float* o = s.pixel(x, y);
          o[0] = sum.x / n, o[1] = sum.y / n, o[2] = sum.z / n, o[3] = 0;  // alpha stays 0: filled
          next[size_t(y) * W + x] = 1;
        }
      }
    known.swap(next);
  }
  return s;
}

}  // namespace

Image composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background,
                          int fill_radius) {
  const Image s = fill_radius > 0 ? fill_surface(surface, pattern, fill_radius) : surface;
  Image out(pattern.width(), pattern.height(), 4);
  const int pc = pattern.channels();
  parallel_for(size_t(out.height()), 16, [&](size_t yb, size_t ye) {
    for (int y = int(yb); y < int(ye); ++y)
      for (int x = 0; x < out.width(); ++x) {
        const float* p = pattern.pixel(x, y);
        const float* c = s.pixel(x, y);
        const float cov = p[pc - 1];
        const Vec3 pat = pc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
        over(out.pixel(x, y), Vec3(c[0], c[1], c[2]) * pat, cov, background);
      }
  });
  return out;
}

Image composite_over(const Image& pattern, const Vec4& background) {
  Image out(pattern.width(), pattern.height(), 4);
  const int pc = pattern.channels();
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const float* p = pattern.pixel(x, y);
      over(out.pixel(x, y), pc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]), p[pc - 1], background);
    }
  return out;
}

Image composite_surface(const Image& surface, const Vec4& background) {
  return composite_over(surface, background);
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
