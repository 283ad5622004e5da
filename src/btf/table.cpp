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

Image btf_light_disc_image(const LowPassBtf& btf, const Vec3& view_local, Vec2 uv, int size, float exposure,
                           bool marks) {
  PELT_CHECK(!btf.empty() && size >= 8) << "size " << size;
  const TexelWeights tw = btf.texel_weights(uv);
  const DirWeights vw = btf.view_weights(view_local);
  std::vector<Vec3> px(size_t(size) * size, Vec3(-1.0f));
  float top = 0;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      // Pixel centre to the disc [-1, 1]^2, y up.
      const Vec2 p((x + 0.5f) / size * 2 - 1, 1 - (y + 0.5f) / size * 2);
      const float r = glm::length(p);
      if (r > 1) continue;
      const float theta = r * 0.5f * kPi;
      const Vec2 d = r > 0 ? p / r : Vec2(1, 0);
      const Vec3 l(std::sin(theta) * d.x, std::sin(theta) * d.y, std::cos(theta));
      const Vec3 c = btf.eval(tw, vw, btf.light_weights(l));
      px[size_t(y) * size + x] = c;
      top = std::max({top, c.x, c.y, c.z});
    }
  }
  if (!(exposure > 0)) exposure = top > 0 ? 1.0f / top : 1.0f;
  Image img(size, size, 3, 0.08f);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const Vec3 c = px[size_t(y) * size + x];
      if (c.x < 0) continue;
      float* q = img.pixel(x, y);
      q[0] = c.x * exposure, q[1] = c.y * exposure, q[2] = c.z * exposure;
    }
  }
  if (marks) {
    for (const HemiDirection& d : btf.lights()) {
      const float r = d.theta_deg / 90.0f, f = radians(d.phi_deg);
      const int cx = int((r * std::cos(f) + 1) * 0.5f * size), cy = int((1 - r * std::sin(f)) * 0.5f * size);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= size || y >= size) continue;
          float* q = img.pixel(x, y);
          q[0] = 0.9f, q[1] = 0.1f, q[2] = 0.1f;
        }
      }
    }
  }
  return img;
}

}  // namespace pelt
