#include <pelt/btf/btf.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>

#include <algorithm>
#include <cmath>

namespace pelt {

LowPassBtf::LowPassBtf(std::vector<HemiDirection> views, std::vector<HemiDirection> lights, int k)
    : views_(std::move(views)), lights_(std::move(lights)), k_(k) {
  PELT_CHECK(k_ >= 1) << "K = " << k_;
  PELT_CHECK(!views_.empty() && !lights_.empty())
      << views_.size() << " views, " << lights_.size() << " lights";
  const size_t n = checked_mul(
      checked_mul(checked_mul(size_t(k_), size_t(k_)), checked_mul(views_.size(), lights_.size())), 3);
  check_allocation(checked_mul(n, sizeof(float)), "the BTF table");
  PELT_CHECK(n < (size_t(1) << 32)) << "BTF table of " << n << " values exceeds 32-bit offsets";
  view_interp_ = HemisphereInterpolator(views_);
  light_interp_ = HemisphereInterpolator(lights_);
  float top = 0;
  for (const HemiDirection& d : views_) PELT_CHECK(d.theta_deg <= 90) << "view theta " << d.theta_deg;
  for (const HemiDirection& d : lights_) {
    PELT_CHECK(d.theta_deg <= kMaxLightThetaDeg) << "light theta " << d.theta_deg;
    top = std::max(top, d.theta_deg);
  }
  below_sampled_ = top > 90.0f;
  fade_start_deg_ = below_sampled_ ? top : std::min(top, 89.0f);
  update_fade();
  data_.assign(n, 0.0f);
}

namespace {
// A direction below the horizon as the horizon direction with the same azimuth (any, when
// straight down), as a point of the hemisphere's disc.
Vec2 horizon_point(const Vec3& d) {
  const float rho = std::sqrt(d.x * d.x + d.y * d.y);
  return rho > 1e-12f ? Vec2(d.x, d.y) / rho : Vec2(1, 0);
}
}  // namespace

DirWeights LowPassBtf::view_weights(const Vec3& v) const {
  if (v.z >= 0) return view_interp_.weights(v);
  return view_interp_.weights_at(horizon_point(v));
}

void LowPassBtf::set_light_below_horizon_deg(float deg) {
  below_deg_ = std::clamp(deg, 0.0f, 60.0f);
  update_fade();
}

void LowPassBtf::update_fade() {
  fade_cos_ = std::cos(radians(fade_start_deg_));
  fade_end_deg_ = 90.0f + below_deg_;
  // At most 150 + 10 degrees: the constructor holds lights to kMaxLightThetaDeg.
  if (below_sampled_) fade_end_deg_ = std::max(fade_end_deg_, fade_start_deg_ + kMeasuredFadeDeg);
  // 90° exactly: cos would be ~4e-8, and a light on the horizon must give nothing there.
  end_cos_ = fade_end_deg_ == 90.0f ? 0.0f : std::cos(radians(fade_end_deg_));
}

DirWeights LowPassBtf::light_weights(const Vec3& l) const {
  const float len = glm::length(l);
  if (!(len > 0)) return DirWeights{};
  const float c = l.z / len;  // cos θ
  if (!(c > end_cos_)) return DirWeights{};
  DirWeights w;
  if (l.z > 0 || below_sampled_) {
    w = light_interp_.weights(l);
  } else {
    w = light_interp_.weights_at(horizon_point(l));
  }
  if (c < fade_cos_) {
    const float t = (c - end_cos_) / (fade_cos_ - end_cos_);
    const float s = t * t * (3.0f - 2.0f * t);
    for (int i = 0; i < w.count; ++i) w.weight[i] *= s;
  }
  return w;
}

TexelWeights LowPassBtf::texel_weights(Vec2 uv) const {
  TexelWeights t;
  const size_t texel_stride = views_.size() * lights_.size() * 3;
  if (k_ == 1) {
    t.count = 1, t.offset[0] = 0, t.texel[0] = 0, t.weight[0] = 1.0f;
    return t;
  }
  auto axis = [&](float c, int& i0, int& i1, float& f) {
    if (!std::isfinite(c)) c = 0;
    const float x = (c - std::floor(c)) * float(k_) - 0.5f;
    const float fl = std::floor(x);
    f = x - fl;
    i0 = int(fl);
    // Wrapped into [0, K): x lies in [-0.5, K - 0.5), so i0 mostly does already (no division).
    if (unsigned(i0) >= unsigned(k_)) i0 = ((i0 % k_) + k_) % k_;
    i1 = i0 + 1 == k_ ? 0 : i0 + 1;
  };
  int x0, x1, y0, y1;
  float fx, fy;
  axis(uv.x, x0, x1, fx);
  axis(uv.y, y0, y1, fy);
  const int xs[2] = {x0, x1}, ys[2] = {y0, y1};
  const float wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy};
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      const float w = wx[a] * wy[b];
      if (!(w > 0)) continue;
      t.texel[t.count] = uint32_t(size_t(ys[b]) * size_t(k_) + size_t(xs[a]));
      t.offset[t.count] = uint32_t(size_t(t.texel[t.count]) * texel_stride);
      t.weight[t.count] = w;
      ++t.count;
    }
  }
  return t;
}

std::vector<HemiDirection> ubo2003_directions() {
  std::vector<HemiDirection> d;
  const int thetas[6] = {0, 15, 30, 45, 60, 75}, counts[6] = {1, 6, 12, 18, 20, 24};
  for (int r = 0; r < 6; ++r) {
    for (int a = 0; a < counts[r]; ++a) d.push_back({float(thetas[r]), 360.0f * float(a) / float(counts[r])});
  }
  return d;
}

}  // namespace pelt
