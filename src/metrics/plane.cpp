#include <pelt/metrics/plane.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pelt::metrics {
namespace {

// Separable pass along rows (horizontal) or columns with clipped, renormalised weights:
// out(i) = sum_k w(k) in(i + k) / sum_k w(k) over the taps k with i + k inside the image.
Plane weighted_pass(const Plane& p, const std::vector<float>& w, bool horizontal) {
  Plane out(p.width, p.height);
  const int r = int(w.size() / 2);
  const int n = horizontal ? p.width : p.height;
  const int m = horizontal ? p.height : p.width;
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) {
      double s = 0, ws = 0;
      for (int k = std::max(-r, -i); k <= std::min(r, n - 1 - i); ++k) {
        const float v = horizontal ? p.at(i + k, j) : p.at(j, i + k);
        s += double(w[size_t(k + r)]) * v;
        ws += w[size_t(k + r)];
      }
      (horizontal ? out.at(i, j) : out.at(j, i)) = float(s / ws);
    }
  }
  return out;
}

Plane gaussian11(const Plane& p) {
  static const std::vector<float> w = [] {
    std::vector<float> k(11);
    for (int i = 0; i < 11; ++i) k[size_t(i)] = std::exp(-float((i - 5) * (i - 5)) / (2.0f * 1.5f * 1.5f));
    return k;
  }();
  return weighted_pass(weighted_pass(p, w, true), w, false);
}

// Squared distance transform of one row or column (Felzenszwalb & Huttenlocher 2012): f holds
// 0 at seeds and a large value elsewhere; d gets min_q ((i - q)^2 + f(q)).
void dt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = int(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto cross = [&](int q, int p) {
    return ((f[size_t(q)] + double(q) * q) - (f[size_t(p)] + double(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = cross(q, v[size_t(k)]);
    // z[0] is -infinity and f is finite, so the loop stops at k = 0 at the latest.
    while (s <= z[size_t(k)]) s = cross(q, v[size_t(--k)]);
    ++k;
    v[size_t(k)] = q;
    z[size_t(k)] = s;
    z[size_t(k) + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[size_t(k) + 1] < q) ++k;
    const double dq = q - v[size_t(k)];
    d[size_t(q)] = dq * dq + f[size_t(v[size_t(k)])];
  }
}

}  // namespace

Plane box_filter(const Plane& p, int radius) {
  PELT_CHECK(radius >= 0) << radius;
  const int w = p.width, h = p.height;
  // Summed-area table in double, one row and column of zeros in front.
  std::vector<double> sat(size_t(w + 1) * size_t(h + 1), 0.0);
  auto S = [&](int x, int y) -> double& { return sat[size_t(y) * size_t(w + 1) + size_t(x)]; };
  for (int y = 0; y < h; ++y) {
    double row = 0;
    for (int x = 0; x < w; ++x) {
      row += p.at(x, y);
      S(x + 1, y + 1) = S(x + 1, y) + row;
    }
  }
  Plane out(w, h);
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - radius), y1 = std::min(h, y + radius + 1);
    for (int x = 0; x < w; ++x) {
      const int x0 = std::max(0, x - radius), x1 = std::min(w, x + radius + 1);
      const double sum = S(x1, y1) - S(x0, y1) - S(x1, y0) + S(x0, y0);
      out.at(x, y) = float(sum / (double(x1 - x0) * (y1 - y0)));
    }
  }
  return out;
}

Plane downsample(const Plane& p, int factor) {
  PELT_CHECK(factor >= 1) << factor;
  const int w = (p.width + factor - 1) / factor, h = (p.height + factor - 1) / factor;
  Plane out(w, h);
  for (int by = 0; by < h; ++by) {
    for (int bx = 0; bx < w; ++bx) {
      double s = 0;
      int n = 0;
      for (int y = by * factor; y < std::min(p.height, (by + 1) * factor); ++y)
        for (int x = bx * factor; x < std::min(p.width, (bx + 1) * factor); ++x) s += p.at(x, y), ++n;
      out.at(bx, by) = float(s / n);
    }
  }
  return out;
}

Plane max_filter(const Plane& p, int radius) {
  PELT_CHECK(radius >= 0) << radius;
  Plane tmp(p.width, p.height), out(p.width, p.height);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      float m = p.at(x, y);
      for (int k = std::max(0, x - radius); k <= std::min(p.width - 1, x + radius); ++k)
        m = std::max(m, p.at(k, y));
      tmp.at(x, y) = m;
    }
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      float m = tmp.at(x, y);
      for (int k = std::max(0, y - radius); k <= std::min(p.height - 1, y + radius); ++k)
        m = std::max(m, tmp.at(x, k));
      out.at(x, y) = m;
    }
  return out;
}

Plane ssim_map(const Plane& a, const Plane& b) {
  PELT_CHECK(a.width == b.width && a.height == b.height) << a.width << "x" << a.height;
  constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  Plane aa(a.width, a.height), bb(a.width, a.height), ab(a.width, a.height);
  for (size_t i = 0; i < a.size(); ++i) {
    aa.v[i] = a.v[i] * a.v[i];
    bb.v[i] = b.v[i] * b.v[i];
    ab.v[i] = a.v[i] * b.v[i];
  }
  const Plane ma = gaussian11(a), mb = gaussian11(b), maa = gaussian11(aa), mbb = gaussian11(bb),
              mab = gaussian11(ab);
  Plane out(a.width, a.height);
  for (size_t i = 0; i < a.size(); ++i) {
    const double mua = ma.v[i], mub = mb.v[i];
    const double va = std::max(0.0, double(maa.v[i]) - mua * mua);
    const double vb = std::max(0.0, double(mbb.v[i]) - mub * mub);
    const double cov = double(mab.v[i]) - mua * mub;
    out.v[i] =
        float(((2 * mua * mub + C1) * (2 * cov + C2)) / ((mua * mua + mub * mub + C1) * (va + vb + C2)));
  }
  return out;
}

Plane distance_to(const Plane& seed) {
  const int w = seed.width, h = seed.height;
  constexpr double kFar = 1e20;
  std::vector<double> grid(seed.size());
  for (size_t i = 0; i < seed.size(); ++i) grid[i] = seed.v[i] != 0.0f ? 0.0 : kFar;
  const size_t n = size_t(std::max(w, h));
  std::vector<double> f, d, z(n + 1);
  std::vector<int> v(n);
  // Columns, then rows.
  f.resize(size_t(h)), d.resize(size_t(h));
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[size_t(y)] = grid[size_t(y) * w + x];
    dt1d(f, d, v, z);
    for (int y = 0; y < h; ++y) grid[size_t(y) * w + x] = d[size_t(y)];
  }
  f.resize(size_t(w)), d.resize(size_t(w));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) f[size_t(x)] = grid[size_t(y) * w + x];
    dt1d(f, d, v, z);
    for (int x = 0; x < w; ++x) grid[size_t(y) * w + x] = d[size_t(x)];
  }
  Plane out(w, h);
  for (size_t i = 0; i < out.size(); ++i)
    out.v[i] = grid[i] >= kFar * 0.5 ? std::numeric_limits<float>::infinity() : float(std::sqrt(grid[i]));
  return out;
}

Plane outline(const Plane& mask) {
  Plane out(mask.width, mask.height);
  auto in = [&](int x, int y) { return mask.at(x, y) >= 0.5f; };
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      const bool c = in(x, y);
      const bool edge = (x > 0 && in(x - 1, y) != c) || (x + 1 < mask.width && in(x + 1, y) != c) ||
                        (y > 0 && in(x, y - 1) != c) || (y + 1 < mask.height && in(x, y + 1) != c);
      out.at(x, y) = edge ? 1.0f : 0.0f;
    }
  return out;
}

}  // namespace pelt::metrics
