#pragma once
// Vector math for pelt: glm underneath, with the few helpers every module needs.
//
// Conventions: right-handed world space, y up unless a scene says otherwise; directions are unit
// vectors unless a name says otherwise; angles in radians inside the library, degrees only at the
// scene-file and command-line boundary.

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <numbers>

// For the few per-fragment helpers the compiler's inliner gives up on inside large templates
// (measured: the texture fetch of the pattern pass).
#define PELT_INLINE [[gnu::always_inline]] inline

namespace pelt {

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using Mat3 = glm::mat3;
using Mat4 = glm::mat4;
using DVec3 = glm::dvec3;
using IVec2 = glm::ivec2;

inline constexpr float kPi = std::numbers::pi_v<float>;

constexpr float radians(float deg) {
  return deg * (kPi / 180.0f);
}
constexpr float degrees(float rad) {
  return rad * (180.0f / kPi);
}

// Unit vector along v, or `fallback` when v is too short to normalise reliably.
inline Vec3 normalize_or(const Vec3& v, const Vec3& fallback, float eps = 1e-12f) {
  const float len2 = glm::dot(v, v);
  return len2 > eps ? v / std::sqrt(len2) : fallback;
}

// A right-handed orthonormal basis (t, b, n) around the unit vector n, continuous except on a
// measure-zero set (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
inline void orthonormal_basis(const Vec3& n, Vec3& t, Vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float bb = n.x * n.y * a;
  t = Vec3(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x);
  b = Vec3(bb, sign + n.y * n.y * a, -n.y);
}

// The BTF frame's first axis at a point with unit normal n and tilt t (docs/design.md, "Frames"):
// t projected onto the tangent plane and normalised; where t is (nearly) parallel to n, the first
// axis of orthonormal_basis(n). One copy in GLSL (src/gl/glsl/common.glsl), the same epsilon.
inline constexpr float kTangentAxisEps = 1e-10f;  // on the squared length of the projection
inline Vec3 tangent_axis(const Vec3& t, const Vec3& n) {
  Vec3 x = t - glm::dot(t, n) * n;
  if (glm::dot(x, x) < kTangentAxisEps) {
    Vec3 b;
    orthonormal_basis(n, x, b);
  }
  return glm::normalize(x);
}

// Angle between two unit vectors, accurate near 0 and pi (unlike acos of the dot product).
inline float angle_between(const Vec3& a, const Vec3& b) {
  return 2.0f * std::atan2(glm::length(a - b), glm::length(a + b));
}

inline bool all_finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace pelt
