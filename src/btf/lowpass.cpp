#include <pelt/btf/lowpass.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <cmath>

namespace pelt {
namespace {

constexpr int kSub = 4;  // intermediate pixels per output texel and axis

// Area-weighted 1D resampling from n source samples to m: output o averages the source interval
// [o n/m, (o+1) n/m). Each source sample's weights sum to m/n over the outputs, so the mean is kept.
struct AreaTaps {
  std::vector<int> start;      // per output: first source index
  std::vector<int> count;      // per output: number of taps
  std::vector<float> weights;  // per output, count[o] weights, summing to 1
  std::vector<int> wstart;
};

AreaTaps area_taps(int n, int m) {
  AreaTaps t;
  const double step = double(n) / double(m);
  for (int o = 0; o < m; ++o) {
    const double a = o * step, b = (o + 1) * step;
    const int x0 = int(std::floor(a)), x1 = std::min(n, int(std::ceil(b)));
    t.start.push_back(x0);
    t.count.push_back(x1 - x0);
    t.wstart.push_back(int(t.weights.size()));
    for (int x = x0; x < x1; ++x) {
      const double ov = std::min(b, double(x + 1)) - std::max(a, double(x));
      t.weights.push_back(float(ov / step));
    }
  }
  return t;
}

// A circular Gaussian over m samples: kernel[d] for offsets d = 0..m-1 (mod m), summing to 1.
std::vector<float> circular_gaussian(int m, double sigma) {
  std::vector<double> k(static_cast<size_t>(m), 0.0);
  const int radius = int(std::ceil(3.0 * sigma));
  double sum = 0;
  for (int d = -radius; d <= radius; ++d) {
    const double g = std::exp(-0.5 * (d / sigma) * (d / sigma));
    k[size_t(((d % m) + m) % m)] += g;
    sum += g;
  }
  std::vector<float> out(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) out[size_t(i)] = float(k[size_t(i)] / sum);
  return out;
}

}  // namespace

std::vector<Vec3> lowpass_image(const Image& image, int k) {
  PELT_CHECK(k >= 1 && k <= image.width() && k <= image.height())
      << "K = " << k << " for a " << image.width() << " x " << image.height() << " image";
  const int w = image.width(), h = image.height(), nc = image.channels();
  auto rgb = [&](int x, int y) {
    const float* p = image.pixel(x, y);
    return nc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
  };
  if (k == 1) {
    // The whole chain reduces to the mean; sum in double so 256 x 256 texels keep full precision.
    glm::dvec3 sum(0.0);
    for (int y = 0; y < h; ++y) {
      glm::dvec3 row(0.0);
      for (int x = 0; x < w; ++x) row += glm::dvec3(rgb(x, y));
      sum += row;
    }
    return {Vec3(sum / double(size_t(w) * size_t(h)))};
  }
  const int m = k * kSub;
  // 1. Area resampling: rows (w -> m), then columns (h -> m).
  const AreaTaps tx = area_taps(w, m), ty = area_taps(h, m);
  std::vector<Vec3> rows(size_t(h) * m);
  for (int y = 0; y < h; ++y) {
    for (int o = 0; o < m; ++o) {
      Vec3 s(0.0f);
      for (int t = 0; t < tx.count[o]; ++t)
        s += tx.weights[size_t(tx.wstart[o] + t)] * rgb(tx.start[o] + t, y);
      rows[size_t(y) * m + o] = s;
    }
  }
  std::vector<Vec3> a(size_t(m) * m);
  for (int o = 0; o < m; ++o) {
    for (int x = 0; x < m; ++x) {
      Vec3 s(0.0f);
      for (int t = 0; t < ty.count[o]; ++t)
        s += ty.weights[size_t(ty.wstart[o] + t)] * rows[size_t(ty.start[o] + t) * m + x];
      a[size_t(o) * m + x] = s;
    }
  }
  // 2. Circular Gaussian, sigma = 0.4 output texel, separable.
  const std::vector<float> g = circular_gaussian(m, 0.4 * kSub);
  std::vector<Vec3> b(a.size());
  for (int y = 0; y < m; ++y) {
    for (int x = 0; x < m; ++x) {
      Vec3 s(0.0f);
      for (int d = 0; d < m; ++d) s += g[size_t(d)] * a[size_t(y) * m + size_t((x + d) % m)];
      b[size_t(y) * m + x] = s;
    }
  }
  for (int y = 0; y < m; ++y) {
    for (int x = 0; x < m; ++x) {
      Vec3 s(0.0f);
      for (int d = 0; d < m; ++d) s += g[size_t(d)] * b[size_t((y + d) % m) * m + x];
      a[size_t(y) * m + x] = s;
    }
  }
  // 3. Box average of each kSub x kSub block; image row 0 is the top, texel row j = 0 the bottom.
  std::vector<Vec3> out(size_t(k) * k);
  const float inv = 1.0f / float(kSub * kSub);
  for (int yk = 0; yk < k; ++yk) {
    for (int i = 0; i < k; ++i) {
      Vec3 s(0.0f);
      for (int dy = 0; dy < kSub; ++dy) {
        for (int dx = 0; dx < kSub; ++dx) s += a[size_t(yk * kSub + dy) * m + size_t(i * kSub + dx)];
      }
      out[size_t(k - 1 - yk) * k + i] = s * inv;
    }
  }
  return out;
}

}  // namespace pelt
