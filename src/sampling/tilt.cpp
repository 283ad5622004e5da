#include <pelt/sampling/tilt.h>

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/core/rng.h>

#include <algorithm>
#include <cmath>

namespace pelt {

Vec3 tilt_from_field(const Vec3& f, const Vec3& n, float elevation) {
  if (!all_finite(f)) return n;
  const float scale = std::max({std::abs(f.x), std::abs(f.y), std::abs(f.z)});
  if (!(scale > 0.0f)) return n;
  const Vec3 fu =
      glm::normalize(f / scale);  // pre-scaled so huge or tiny vectors neither overflow nor vanish
  // The tangential part, orthogonalised twice so a stays in the tangent plane to rounding even when
  // the projection is short.
  Vec3 p = fu - glm::dot(fu, n) * n;
  p -= glm::dot(p, n) * n;
  const float s = glm::length(p);  // sine of the angle between f and n
  // Within rounding of parallel the azimuth is noise and its weight cos(e) would be below 5e-10:
  // the tilt is the normal itself (a step far under float resolution).
  if (s <= 1e-6f) return n;
  const Vec3 a = p / s;
  float e = elevation;
  if (s < kTiltFallbackSine) {
    // Rise toward the normal: smoothstep keeps the elevation C1 where the band begins.
    const float x = s / kTiltFallbackSine, w = x * x * (3.0f - 2.0f * x);
    e = 0.5f * kPi - (0.5f * kPi - elevation) * w;
  }
  return normalize_or(std::cos(e) * a + std::sin(e) * n, n);
}

Vec3 jitter_direction(const Vec3& t, float jitter, float u1, float u2) {
  // 1 - cos(theta) uniform in [0, 1 - cos J]; 1 - cos J = 2 sin^2(J / 2) keeps small cones exact.
  const float h = std::sin(0.5f * jitter);
  const float one_minus_cos = u1 * 2.0f * h * h;
  const float cos_t = 1.0f - one_minus_cos;
  const float sin_t = std::sqrt(std::max(0.0f, one_minus_cos * (2.0f - one_minus_cos)));
  const float phi = 2.0f * kPi * u2;
  Vec3 b1, b2;
  orthonormal_basis(t, b1, b2);
  return normalize_or(cos_t * t + sin_t * (std::cos(phi) * b1 + std::sin(phi) * b2), t);
}

void check_tilt_desc(const Mesh& mesh, const TiltDesc& desc, const std::string& mesh_file) {
  if (desc.mode == TiltMode::Vertex && mesh.tilts.empty())
    throw InputError(mesh_file,
                     "tilt.mode is \"vertex\" but the mesh has no per-vertex tilt directions (PLY vertex "
                     "properties tx, ty, tz)");
}

TiltField::TiltField(const Mesh& mesh, const TiltDesc& desc)
    : mesh_(mesh), mode_(desc.mode), direction_(desc.direction), point_(desc.point.value_or(Vec3(0))) {
  if ((mode_ == TiltMode::Toward || mode_ == TiltMode::Away) && !desc.point) point_ = mesh.bounds().center();
  if (mode_ == TiltMode::Vertex) {
    PELT_CHECK(mesh.tilts.size() == mesh.positions.size())
        << mesh.tilts.size() << " tilts for " << mesh.positions.size() << " vertices (check_tilt_desc first)";
  }
}

Vec3 TiltField::at(const SurfacePoints& pts, size_t i) const {
  switch (mode_) {
    case TiltMode::Normal:
      return pts.normal[i];
    case TiltMode::Direction:
      return direction_;
    case TiltMode::Toward:
      return point_ - pts.position[i];
    case TiltMode::Away:
      return pts.position[i] - point_;
    case TiltMode::Vertex: {
      const glm::uvec3& t = mesh_.triangles[pts.triangle[i]];
      const Vec3& b = pts.bary[i];
      return b.x * mesh_.tilts[t.x] + b.y * mesh_.tilts[t.y] + b.z * mesh_.tilts[t.z];
    }
  }
  return pts.normal[i];
}

void compute_tilts(const Mesh& mesh, const TiltDesc& desc, SurfacePoints& points) {
  PELT_CHECK(desc.elevation_deg >= 0 && desc.elevation_deg <= 90) << desc.elevation_deg;
  PELT_CHECK(desc.jitter_deg >= 0 && desc.jitter_deg <= 90) << desc.jitter_deg;
  const TiltField field(mesh, desc);
  const float elevation = radians(desc.elevation_deg), jitter = radians(desc.jitter_deg);
  const uint64_t base = mix64(desc.seed);
  points.tilt.resize(points.size());
  parallel_for(points.size(), 1 << 14, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3& n = points.normal[i];
      Vec3 t = desc.mode == TiltMode::Normal ? n : tilt_from_field(field.at(points, i), n, elevation);
      if (jitter > 0.0f) {
        Rng rng(mix64(base + i));  // one generator a point: same result on any thread count
        const float u1 = rng.uniform(), u2 = rng.uniform();
        t = jitter_direction(t, jitter, u1, u2);
        const float below = glm::dot(t, n);
        if (below < 0.0f) t = normalize_or(t - 2.0f * below * n, n);  // mirror out of the surface
      }
      points.tilt[i] = t;
    }
  });
}

}  // namespace pelt
