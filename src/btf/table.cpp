#include <pelt/btf/table.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <vector>

namespace pelt {
namespace {

// Offsets of each direction's cell along one axis, with a separator line where θ changes.
std::vector<int> cell_starts(const std::vector<HemiDirection>& d, int cell, int& total) {
  std::vector<int> start;
  int at = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (i > 0 && d[i].theta_deg != d[i - 1].theta_deg) ++at;  // one-pixel ring separator
    start.push_back(at);
    at += cell;
  }
  total = at;
  return start;
}

}  // namespace

Image btf_table_image(const LowPassBtf& btf, int cell, float exposure) {
  PELT_CHECK(!btf.empty() && cell >= 1) << "cell " << cell;
  const int k = btf.k();
  const int texel_px = std::max(1, cell / k);
  cell = texel_px * k;
  if (!(exposure > 0)) {
    std::vector<float> v(btf.data());
    const size_t at = std::min(v.size() - 1, size_t(double(v.size()) * 0.99));
    std::nth_element(v.begin(), v.begin() + long(at), v.end());
    exposure = v[at] > 0 ? 1.0f / v[at] : 1.0f;
  }
  int w = 0, h = 0;
  const std::vector<int> xs = cell_starts(btf.lights(), cell, w), ys = cell_starts(btf.views(), cell, h);
  Image img(w, h, 3, 0.08f);
  for (int v = 0; v < btf.view_count(); ++v) {
    for (int l = 0; l < btf.light_count(); ++l) {
      for (int py = 0; py < cell; ++py) {
        const int j = k - 1 - py / texel_px;  // v up: texel row 0 at the bottom of the cell
        for (int px = 0; px < cell; ++px) {
          const Vec3 c = btf.sample(px / texel_px, j, v, l) * exposure;
          float* p = img.pixel(xs[size_t(l)] + px, ys[size_t(v)] + py);
          p[0] = c.x, p[1] = c.y, p[2] = c.z;
        }
      }
    }
  }
  return img;
}

}  // namespace pelt
