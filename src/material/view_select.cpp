#include <pelt/material/view_select.h>

#include <pelt/core/error.h>

#include <algorithm>

namespace pelt {

ViewChoice select_view(const MaterialUnit& unit, float theta, float phi) {
  PELT_CHECK(unit.finalized()) << "select_view on a unit that was not finalized";
  ViewChoice c;
  c.count = 1;
  int best = 0;
  if (unit.kind == UnitKind::Isotropic) {
    float bd = std::abs(unit.views[0].theta - theta);
    for (size_t i = 1; i < unit.views.size(); ++i) {
      const float d = std::abs(unit.views[i].theta - theta);
      if (d < bd) bd = d, best = int(i);
    }
  } else {
    const Vec3 d = unit_direction(theta, phi);
    float bd = glm::dot(d, unit.directions[0]);
    for (size_t i = 1; i < unit.directions.size(); ++i) {
      const float x = glm::dot(d, unit.directions[i]);
      if (x > bd) bd = x, best = int(i);
    }
  }
  c.views[0] = {best, 1.0f};
  return c;
}

namespace {

ViewChoice single(int i) {
  ViewChoice c;
  c.count = 1;
  c.views[0] = {i, 1.0f};
  return c;
}

ViewChoice blend_isotropic(const MaterialUnit& unit, float theta) {
  const std::vector<int>& order = unit.by_theta;
  const auto th = [&](size_t k) { return unit.views[size_t(order[k])].theta; };
  if (!(theta > th(0))) return single(order[0]);  // also NaN
  if (theta >= th(order.size() - 1)) return single(order.back());
  size_t k = 1;
  while (th(k) < theta) ++k;  // th(k-1) < theta <= th(k)
  if (th(k) == theta) return single(order[k]);
  const float w = (theta - th(k - 1)) / (th(k) - th(k - 1));
  ViewChoice c;
  c.count = 2;
  const ViewWeight a{order[k - 1], 1.0f - w}, b{order[k], w};
  c.views[0] = a.weight >= b.weight ? a : b;
  c.views[1] = a.weight >= b.weight ? b : a;
  return c;
}

ViewChoice blend_anisotropic(const MaterialUnit& unit, float theta, float phi) {
  const Vec3 d = unit_direction(theta, phi);
  // The four nearest views by chord distance, kept sorted (ties keep the earlier view first).
  int idx[4] = {-1, -1, -1, -1};
  float dist[4] = {2.0f, 2.0f, 2.0f, 2.0f};
  for (size_t i = 0; i < unit.directions.size(); ++i) {
    const float c = glm::length(d - unit.directions[i]);
    if (idx[3] >= 0 && !(c < dist[3])) continue;  // no nearer than the current fourth
    int k = 3;
    while (k > 0 && (idx[k - 1] < 0 || c < dist[k - 1])) {
      dist[k] = dist[k - 1], idx[k] = idx[k - 1];
      --k;
    }
    dist[k] = c, idx[k] = int(i);
  }
  if (dist[0] < 1e-5f || idx[1] < 0) return single(idx[0]);
  const float cut = idx[3] >= 0 ? dist[3] : 2.0f;
  ViewChoice c;
  float w[3], sum = 0.0f;
  for (int k = 0; k < 3; ++k) {
    w[k] = idx[k] >= 0 ? std::max(0.0f, 1.0f / dist[k] - 1.0f / cut) : 0.0f;
    sum += w[k];
  }
  // Four or more equally near (up to rounding, as on the axis of a ring of views): share equally.
  if (!(sum > 0.0f) || cut - dist[0] < 1e-6f) {
    int n = 0;
    for (int k = 0; k < 3; ++k) n += idx[k] >= 0;
    for (int k = 0; k < 3; ++k) w[k] = idx[k] >= 0 ? 1.0f / float(n) : 0.0f;
    sum = 1.0f;
  }
  for (int k = 0; k < 3; ++k) {
    if (w[k] > 0.0f) c.views[size_t(c.count++)] = {idx[k], w[k] / sum};
  }
  // Sorted by distance, so by weight too (weights fall with distance); renormalise exactly.
  float total = 0.0f;
  for (int k = 0; k < c.count; ++k) total += c.views[size_t(k)].weight;
  for (int k = 0; k < c.count; ++k) c.views[size_t(k)].weight /= total;
  return c;
}

}  // namespace

ViewChoice blend_views(const MaterialUnit& unit, float theta, float phi) {
  PELT_CHECK(unit.finalized()) << "blend_views on a unit that was not finalized";
  if (unit.views.size() == 1) return single(0);
  return unit.kind == UnitKind::Isotropic ? blend_isotropic(unit, theta)
                                          : blend_anisotropic(unit, theta, phi);
}

ViewChoice choose_views(const MaterialUnit& unit, UnitSelect mode, float theta, float phi) {
  return mode == UnitSelect::Nearest ? select_view(unit, theta, phi) : blend_views(unit, theta, phi);
}

TiltFrame make_tilt_frame(const Vec3& t, const Vec3& n, const Vec3& fallback) {
  TiltFrame f;
  f.t = t;
  Vec3 r = n - glm::dot(n, t) * t;
  if (glm::dot(r, r) < 1e-8f) r = fallback - glm::dot(fallback, t) * t;
  if (glm::dot(r, r) < 1e-8f) {
    Vec3 a, b;
    orthonormal_basis(t, a, b);
    r = a;
  }
  f.r = glm::normalize(r);
  f.s = glm::cross(t, f.r);
  return f;
}

namespace {
// v in the frame's axes, and its angle from the frame's t axis (accurate at the poles).
Vec3 in_frame(const TiltFrame& f, const Vec3& v) {
  return {glm::dot(v, f.r), glm::dot(v, f.s), glm::dot(v, f.t)};
}
float theta_of(const Vec3& l) {
  return std::atan2(std::sqrt(l.x * l.x + l.y * l.y), l.z);
}
}  // namespace

float view_theta(const TiltFrame& f, const Vec3& v) {
  return theta_of(in_frame(f, v));
}

ViewAngles view_angles(const TiltFrame& f, const Vec3& v) {
  const Vec3 l = in_frame(f, v);
  const float x = l.x, y = l.y;
  ViewAngles a;
  a.theta = theta_of(l);
  if (x * x + y * y > 1e-14f) {
    a.phi = std::atan2(y, x);
    if (a.phi < 0.0f) a.phi += 2.0f * kPi;
    if (a.phi >= 2.0f * kPi) a.phi = 0.0f;
  }
  return a;
}

}  // namespace pelt
