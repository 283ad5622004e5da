// Tilt fields: unit length, exact elevation, azimuth along the projected field, the smooth
// fallback where the field is parallel to the normal, the jitter distribution, determinism.
#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/core/rng.h>
#include <pelt/sampling/tilt.h>

#include <gtest/gtest.h>

#include "stats_helpers.h"

#include <cstring>

namespace pelt {
namespace {

// Angle between t and the tangent plane of n, accurate at every angle (asin is not near 90°).
double elevation_of(const Vec3& t, const Vec3& n) {
  const DVec3 td(t), nd(n);
  const double up = glm::dot(td, nd);
  return std::atan2(up, glm::length(td - up * nd));
}

SurfacePoints sample(const Mesh& mesh, int64_t count, uint64_t seed = 1) {
  SamplingDesc d;
  d.method = SamplingMethod::Random;
  d.count = count;
  d.seed = seed;
  return sample_surface(mesh, d);
}

// A 1 x 1 grid of quads in the z = 0 plane (normal +z) with a per-vertex tilt field that turns
// with x: (cos 3x, sin 3x, 0.5).
Mesh tilted_grid(int n) {
  RawMesh raw;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = float(i) / float(n), y = float(j) / float(n);
      raw.positions.push_back(Vec3(x, y, 0));
      raw.tilts.push_back(Vec3(std::cos(3 * x), std::sin(3 * x), 0.5f));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i);
      raw.polygons.push_back({a, a + 1, a + uint32_t(n) + 2, a + uint32_t(n) + 1});
    }
  return finalize_mesh(raw, "grid");
}

TiltDesc tilt_desc(TiltMode mode, float elevation, float jitter = 0) {
  TiltDesc d;
  d.mode = mode;
  d.elevation_deg = elevation;
  d.jitter_deg = jitter;
  d.direction = glm::normalize(Vec3(0.3f, -1.0f, 0.2f));
  d.point = Vec3(0.4f, -0.2f, 0.1f);
  return d;
}

// Every mode at several elevations on the sphere (all normal directions occur) and on a tilted
// grid: unit tilts; where the field is clear of the normal, elevation exact to 1e-4 rad and the
// azimuth along the projected field; inside the fallback band, never below the elevation.
TEST(Tilt, ElevationAzimuthAndLengthForEveryMode) {
  const Mesh sphere = testing::load_data_mesh("sphere.obj");
  const Mesh grid = tilted_grid(8);
  struct Case {
    const Mesh* mesh;
    TiltMode mode;
  };
  const Case cases[] = {{&sphere, TiltMode::Direction}, {&sphere, TiltMode::Toward},
                        {&sphere, TiltMode::Away},      {&grid, TiltMode::Vertex},
                        {&grid, TiltMode::Direction},   {&grid, TiltMode::Toward}};
  for (const Case& c : cases) {
    SurfacePoints pts = sample(*c.mesh, 4000);
    for (float e_deg : {0.0f, 30.0f, 60.0f, 89.0f, 90.0f}) {
      const TiltDesc d = tilt_desc(c.mode, e_deg);
      compute_tilts(*c.mesh, d, pts);
      const TiltField field(*c.mesh, d);
      size_t clear = 0;
      for (size_t i = 0; i < pts.size(); ++i) {
        const Vec3 t = pts.tilt[i], n = pts.normal[i];
        ASSERT_TRUE(all_finite(t));
        ASSERT_NEAR(glm::length(t), 1.0f, 1e-6f);
        const Vec3 f = glm::normalize(field.at(pts, i));
        const Vec3 tangential = f - glm::dot(f, n) * n;
        const double e = elevation_of(t, n);
        if (glm::length(tangential) >= kTiltFallbackSine) {
          ++clear;
          ASSERT_NEAR(e, double(radians(e_deg)), 1e-4) << "point " << i << " elevation " << e_deg;
          if (e_deg < 90.0f) {
            const Vec3 t_tan = glm::normalize(t - glm::dot(t, n) * n);
            ASSERT_GT(glm::dot(t_tan, glm::normalize(tangential)), 1.0f - 1e-5f);
          }
        } else {
          ASSERT_GE(e, double(radians(e_deg)) - 1e-4);
        }
      }
      EXPECT_GT(clear, pts.size() / 2);
    }
  }
}

TEST(Tilt, NormalModeIsTheNormal) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  SurfacePoints pts = sample(mesh, 1000);
  compute_tilts(mesh, tilt_desc(TiltMode::Normal, 30), pts);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts.tilt[i], pts.normal[i]);
}

TEST(Tilt, TowardAndAwayPointAtAndFromThePoint) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  SurfacePoints pts = sample(mesh, 2000);
  TiltDesc d = tilt_desc(TiltMode::Toward, 20);
  d.point.reset();  // default: the bounds centre
  const Vec3 c = mesh.bounds().center();
  compute_tilts(mesh, d, pts);
  SurfacePoints away = pts;
  d.mode = TiltMode::Away;
  compute_tilts(mesh, d, away);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 n = pts.normal[i], to = c - pts.position[i];
    const Vec3 to_tan = to - glm::dot(to, n) * n;
    if (glm::length(to_tan) < kTiltFallbackSine * glm::length(to)) continue;
    EXPECT_GT(glm::dot(pts.tilt[i], to_tan), 0.0f);
    EXPECT_LT(glm::dot(away.tilt[i], to_tan), 0.0f);
  }
}

// Field parallel (or antiparallel) to the normal, zero, NaN, infinite or huge: never NaN, the
// normal itself where the direction is undefined, and continuous as the field sweeps through
// the normal.
TEST(Tilt, DegenerateFieldsFallBackSmoothly) {
  const Vec3 normals[] = {Vec3(0, 0, 1), Vec3(0, 0, -1), glm::normalize(Vec3(1, 2, 3)), Vec3(1, 0, 0)};
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (const Vec3& n : normals) {
    for (float e : {0.0f, 0.5f, 1.5707964f}) {
      EXPECT_EQ(tilt_from_field(n, n, e), n);
      EXPECT_EQ(tilt_from_field(-n, n, e), n);
      EXPECT_EQ(tilt_from_field(Vec3(0), n, e), n);
      EXPECT_EQ(tilt_from_field(Vec3(nan, 0, 0), n, e), n);
      EXPECT_EQ(tilt_from_field(Vec3(inf, 1, 0), n, e), n);
      const Vec3 huge = tilt_from_field(Vec3(3e38f, -3e38f, 1e38f), n, e);
      EXPECT_TRUE(all_finite(huge));
      EXPECT_NEAR(glm::length(huge), 1.0f, 1e-6f);
      EXPECT_NEAR(glm::length(tilt_from_field(Vec3(1e-30f, 2e-30f, 0), n, e)), 1.0f, 1e-6f);
    }
    // Sweep f through n (and through -n) in 20,001 steps of 2e-5 rad: t moves continuously.
    Vec3 u, v;
    orthonormal_basis(n, u, v);
    for (float base : {0.0f, kPi}) {
      Vec3 prev(0);
      float worst = 0;
      for (int k = -10000; k <= 10000; ++k) {
        const float a = base + float(k) * 2e-5f;
        const Vec3 t = tilt_from_field(std::cos(a) * n + std::sin(a) * u, n, radians(30));
        ASSERT_TRUE(all_finite(t));
        if (k > -10000) worst = std::max(worst, glm::length(t - prev));
        prev = t;
      }
      EXPECT_LT(worst, 2e-3f) << "base " << base;
    }
  }
}

// A `direction` field along the sphere's axis has both poles in the fallback: finite, unit, and
// rising with the smoothstep toward the normal (at half the band's sine, halfway from 30° to 90°).
TEST(Tilt, SpherePolesRiseTowardTheNormal) {
  const Mesh sphere = testing::load_data_mesh("sphere.obj");
  SurfacePoints pts = sample(sphere, 20000);
  TiltDesc d = tilt_desc(TiltMode::Direction, 30);
  d.direction = Vec3(0, 1, 0);
  compute_tilts(sphere, d, pts);
  size_t near_pole = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(all_finite(pts.tilt[i]));
    ASSERT_NEAR(glm::length(pts.tilt[i]), 1.0f, 1e-6f);
    const Vec3 n = pts.normal[i];
    const float s = std::sqrt(std::max(0.0f, 1.0f - n.y * n.y));
    if (s < 0.5f * kTiltFallbackSine) {
      ++near_pole;
      EXPECT_GE(elevation_of(pts.tilt[i], n), radians(60) - 1e-3);
    }
  }
  EXPECT_GT(near_pole, 5u);
  EXPECT_EQ(tilt_from_field(Vec3(0, 1, 0), Vec3(0, 1, 0), radians(30)), Vec3(0, 1, 0));
}

TEST(Tilt, VertexModeNeedsTiltsAndFollowsThem) {
  const Mesh plain = testing::load_data_mesh("sphere.obj");
  try {
    check_tilt_desc(plain, tilt_desc(TiltMode::Vertex, 30), "sphere.obj");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "sphere.obj");
    EXPECT_NE(std::string(e.what()).find("tx, ty, tz"), std::string::npos);
  }
  EXPECT_NO_THROW(check_tilt_desc(plain, tilt_desc(TiltMode::Toward, 30), "sphere.obj"));
  const Mesh grid = tilted_grid(4);
  EXPECT_NO_THROW(check_tilt_desc(grid, tilt_desc(TiltMode::Vertex, 30), "grid"));
  SurfacePoints pts = sample(grid, 2000);
  compute_tilts(grid, tilt_desc(TiltMode::Vertex, 30), pts);
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::uvec3 t = grid.triangles[pts.triangle[i]];
    const Vec3 b = pts.bary[i];
    Vec3 f = b.x * grid.tilts[t.x] + b.y * grid.tilts[t.y] + b.z * grid.tilts[t.z];
    f.z = 0;  // the grid's normal is +z
    const Vec3 expect = std::cos(radians(30)) * glm::normalize(f) + std::sin(radians(30)) * Vec3(0, 0, 1);
    EXPECT_LT(glm::length(pts.tilt[i] - expect), 1e-5f) << i;
  }
}

// Jitter: the angle theta from the unjittered tilt follows P(theta <= x) = (1 - cos x) / (1 - cos
// J) (KS test at the 0.001 level) and the azimuth around it is uniform (chi-square, 16 bins). A
// sampler with theta uniform in [0, J] (not uniform by solid angle) fails the same KS test.
TEST(Tilt, JitterIsUniformInItsCone) {
  const Mesh sphere = testing::load_data_mesh("sphere.obj");
  SurfacePoints base = sample(sphere, 20000);
  const float jitter_deg = 20;
  const double J = radians(jitter_deg);
  compute_tilts(sphere, tilt_desc(TiltMode::Toward, 45), base);
  SurfacePoints jit = base;
  compute_tilts(sphere, tilt_desc(TiltMode::Toward, 45, jitter_deg), jit);
  std::vector<double> theta;
  std::vector<double> bins(16, 0);
  for (size_t i = 0; i < base.size(); ++i) {
    const Vec3 t0 = base.tilt[i], t = jit.tilt[i];
    ASSERT_NEAR(glm::length(t), 1.0f, 1e-6f);
    ASSERT_GE(glm::dot(t, jit.normal[i]), 0.0f);  // J <= e: never into the surface
    const double th = angle_between(t0, t);
    ASSERT_LE(th, J + 1e-5);
    theta.push_back(th);
    Vec3 u, v;
    orthonormal_basis(t0, u, v);
    const double phi = std::atan2(glm::dot(t, v), glm::dot(t, u)) + kPi;
    bins[std::min<size_t>(15, size_t(phi / (2 * kPi) * 16))] += 1;
  }
  auto cdf = [&](double x) { return (1 - std::cos(std::min(x, J))) / (1 - std::cos(J)); };
  const double crit = testing::ks_critical_001(theta.size());
  EXPECT_LT(testing::ks_statistic(theta, cdf), crit);
  EXPECT_LT(testing::chi_square(bins, std::vector<double>(16, double(base.size()) / 16)),
            testing::chi_square_critical_001(15));
  Rng rng(1);
  std::vector<double> wrong(theta.size());
  for (double& w : wrong) w = rng.uniform_double() * J;
  EXPECT_GT(testing::ks_statistic(wrong, cdf), 5 * crit);
}

// With J > e some jittered tilts would dip below the surface: they are mirrored out of it.
TEST(Tilt, JitterNeverPointsIntoTheSurface) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  SurfacePoints pts = sample(mesh, 5000);
  compute_tilts(mesh, tilt_desc(TiltMode::Direction, 5, 40), pts);
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_GE(glm::dot(pts.tilt[i], pts.normal[i]), -1e-6f);
    EXPECT_NEAR(glm::length(pts.tilt[i]), 1.0f, 1e-6f);
  }
}

TEST(Tilt, DeterministicForASeedOnAnyThreadCount) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  const SurfacePoints pts = sample(mesh, 40000);
  const int before = thread_count();
  auto run = [&](int threads, uint64_t seed) {
    set_thread_count(threads);
    SurfacePoints p = pts;
    TiltDesc d = tilt_desc(TiltMode::Toward, 30, 8);
    d.seed = seed;
    compute_tilts(mesh, d, p);
    return p.tilt;
  };
  const std::vector<Vec3> a = run(1, 2), b = run(2, 2), c = run(5, 2), other = run(2, 3);
  set_thread_count(before);
  auto same = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
    return std::memcmp(x.data(), y.data(), x.size() * sizeof(Vec3)) == 0;
  };
  EXPECT_TRUE(same(a, b));
  EXPECT_TRUE(same(a, c));
  EXPECT_FALSE(same(a, other));
}

}  // namespace
}  // namespace pelt
