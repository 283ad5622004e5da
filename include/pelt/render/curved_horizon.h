#pragma once
// The horizon of fur on a curved body. A BTF is measured on a flat patch, where a light at 90°
// from the normal grazes an endless layer of fur and lights none of it (the acquired fur sends
// 0.000 there). On a body of radius R the fur is a shell of height h over the skin, and the tips
// see a light until it is an angle Δ = acos(R / (R + h)) past the skin's horizon; near the
// terminator the light crosses a short chord of fur, not an endless one. A path-traced groom is
// lit there (docs/fidelity.md: the dark pixels along the bunny's terminator), a flat BTF is not.
//
// The reading taken: the light's angle θ to the normal is remapped before the BTF lookup so that
// the curved shell's horizon 90° + Δ lands on the flat patch's 90°, and nothing changes where
// the light is high:
//
//   θ' = θ                     for θ ≤ 90° − Δ,
//   θ' = (θ + 90° − Δ) / 2     for 90° − Δ < θ ≤ 90° + Δ,
//   θ' = θ − Δ                 beyond (the BTF's own fade below the horizon then applies),
//
// continuous and monotone, the azimuth kept. R is the local radius of the convex body (the
// vertex's curvature, below), h the strands' height above the skin (micropolygon height times
// the sine of the tilt elevation). Concave places (κ ≤ 0) keep Δ = 0: there the neighbours hide
// the horizon rather than open it.

#include <pelt/core/math.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace pelt {

// The largest Δ (thin parts such as ears would otherwise see all round).
inline constexpr float kMaxHorizonLift = 0.25f * kPi;

// Per vertex, the convex curvature κ (1 / radius): the mean over the vertex's edges of the
// normal curvature (n_i − n_j) · (p_i − p_j) / |p_i − p_j|², negative values counted as 0,
// then averaged once with the neighbours (the per-edge estimate is noisy on fine meshes).
std::vector<float> convex_curvature(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                    const std::vector<glm::uvec3>& triangles);

// Δ of a vertex of curvature κ under fur of height h (both in world units).
inline float horizon_lift(float curvature, float fur_height) {
  const float hk = std::max(0.0f, curvature * fur_height);
  return std::min(kMaxHorizonLift, std::acos(1.0f / (1.0f + hk)));
}

// The light direction in the local frame (z = normal; unit) remapped by Δ = `lift` (radians).
inline Vec3 lift_horizon(const Vec3& light_local, float lift) {
  // θ ≤ 90° − Δ, i.e. cos θ ≥ sin Δ: unchanged (most lights), without the trigonometry.
  if (light_local.z >= std::sin(lift)) return light_local;
  const float z = std::clamp(light_local.z, -1.0f, 1.0f);
  const float theta = std::acos(z), t0 = 0.5f * kPi - lift;
  const float t = theta <= 0.5f * kPi + lift ? 0.5f * (theta + t0) : theta - lift;
  const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
  if (!(s > 1e-6f)) return Vec3(std::sin(t), 0.0f, std::cos(t));  // straight below: any azimuth
  const float k = std::sin(t) / s;
  return Vec3(light_local.x * k, light_local.y * k, std::cos(t));
}

}  // namespace pelt
