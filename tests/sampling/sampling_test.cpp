// Surface sampling: area uniformity (chi-square, with a wrong sampler shown to fail), point
// attributes, determinism across seeds and thread counts, blue-noise spacing.
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/rng.h>
#include <pelt/sampling/spacing.h>
#include <pelt/sampling/surface_points.h>

#include <gtest/gtest.h>

#include "stats_helpers.h"

#include <cstring>

namespace pelt {
namespace {

using testing::chi_square;
using testing::chi_square_critical_001;

SamplingDesc desc(SamplingMethod method, int64_t count, uint64_t seed) {
  SamplingDesc d;
  d.method = method;
  d.count = count;
  d.seed = seed;
  return d;
}

std::vector<double> counts_per_triangle(const std::vector<uint32_t>& tri, size_t triangles) {
  std::vector<double> c(triangles, 0.0);
  for (uint32_t t : tri) c[t] += 1;
  return c;
}

std::vector<double> expected_per_triangle(const Mesh& mesh, size_t n) {
  std::vector<double> e(mesh.triangles.size());
  const double area = mesh.surface_area();
  for (size_t t = 0; t < e.size(); ++t) e[t] = double(n) * mesh.triangle_area(t) / area;
  return e;
}

// Sums per-triangle values into `groups` runs of consecutive triangles.
std::vector<double> grouped(const std::vector<double>& v, size_t groups) {
  std::vector<double> g(groups, 0.0);
  for (size_t i = 0; i < v.size(); ++i) g[i * groups / v.size()] += v[i];
  return g;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool identical(const SurfacePoints& a, const SurfacePoints& b) {
  return same_bits(a.position, b.position) && same_bits(a.normal, b.normal) &&
         same_bits(a.face_normal, b.face_normal) && same_bits(a.tilt, b.tilt) && same_bits(a.bary, b.bary) &&
         same_bits(a.uv, b.uv) && same_bits(a.triangle, b.triangle) && a.has_uv == b.has_uv;
}

TEST(AreaSampler, TableReproducesAreaFractions) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  const AreaSampler s(mesh);
  const std::vector<double> p = s.probabilities();
  const double area = mesh.surface_area();
  EXPECT_NEAR(s.total_area(), area, 1e-9 * area);
  double worst = 0;
  for (size_t t = 0; t < p.size(); ++t)
    worst = std::max(worst, std::abs(p[t] - mesh.triangle_area(t) / area));
  EXPECT_LT(worst, 1e-8);  // float probabilities: ~1e-7 relative of 1/T
}

// Counts per triangle on a fan whose triangle areas differ 64-fold: the correct sampler passes
// the 0.001-level chi-square test at three fixed seeds; picking triangles uniformly (the classic
// mistake) fails it by far.
TEST(SampleSurface, CountsPerTriangleFollowAreas) {
  const Mesh mesh = testing::uneven_fan(64);
  const size_t n = 64000;
  const double critical = chi_square_critical_001(double(mesh.triangles.size() - 1));
  const std::vector<double> expected = expected_per_triangle(mesh, n);
  for (uint64_t seed : {1, 2, 3}) {
    const SurfacePoints pts = sample_surface(mesh, desc(SamplingMethod::Random, int64_t(n), seed));
    const double x2 = chi_square(counts_per_triangle(pts.triangle, mesh.triangles.size()), expected);
    EXPECT_LT(x2, critical) << "seed " << seed;
  }
  // The wrong sampler: every triangle equally likely.
  Rng rng(7);
  std::vector<uint32_t> wrong(n);
  for (auto& t : wrong) t = rng.below(uint32_t(mesh.triangles.size()));
  const double x2_wrong = chi_square(counts_per_triangle(wrong, mesh.triangles.size()), expected);
  EXPECT_GT(x2_wrong, 10 * critical);
}

// Uniformity inside a triangle: the four midpoint sub-triangles get a quarter each. A warp that
// is not area-preserving (b = (1 - u1 - u2 (1 - u1), u1, u2 (1 - u1)), the "obvious" one) fails.
TEST(SampleSurface, UniformInsideATriangle) {
  RawMesh raw;
  raw.positions = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0.5f, 2, 0)};
  raw.polygons = {{0, 1, 2}};
  const Mesh mesh = finalize_mesh(raw, "tri");
  const size_t n = 40000;
  // Sub-triangle of barycentrics b: the corner one whose weight exceeds 1/2, or the middle one.
  auto region = [](const Vec3& b) { return b.x > 0.5f ? 0 : b.y > 0.5f ? 1 : b.z > 0.5f ? 2 : 3; };
  const std::vector<double> expected(4, double(n) / 4);
  const double critical = chi_square_critical_001(3);  // 16.27
  for (uint64_t seed : {1, 2}) {
    const SurfacePoints pts = sample_surface(mesh, desc(SamplingMethod::Random, int64_t(n), seed));
    std::vector<double> c(4, 0);
    for (const Vec3& b : pts.bary) c[size_t(region(b))] += 1;
    EXPECT_LT(chi_square(c, expected), critical) << "seed " << seed;
  }
  Rng rng(3);
  std::vector<double> c(4, 0);
  for (size_t i = 0; i < n; ++i) {
    const float u1 = rng.uniform(), u2 = rng.uniform();
    const Vec3 b(1 - u1 - u2 * (1 - u1), u1, u2 * (1 - u1));
    c[size_t(region(b))] += 1;
  }
  EXPECT_GT(chi_square(c, expected), 10 * critical);
}

// On the bunny (6,598 triangles of varied size) in 100 groups of consecutive triangles, for both
// methods: blue noise keeps area-uniform density (its counts vary less than independent points',
// so it passes the same test with room to spare).
TEST(SampleSurface, BunnyRegionsFollowAreasForBothMethods) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  const size_t groups = 100;
  const double critical = chi_square_critical_001(double(groups - 1));
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise}) {
    const size_t n = m == SamplingMethod::Random ? 50000 : 20000;
    const SurfacePoints pts = sample_surface(mesh, desc(m, int64_t(n), 5));
    ASSERT_EQ(pts.size(), n);
    const double x2 = chi_square(grouped(counts_per_triangle(pts.triangle, mesh.triangles.size()), groups),
                                 grouped(expected_per_triangle(mesh, n), groups));
    EXPECT_LT(x2, critical) << (m == SamplingMethod::Random ? "random" : "blue noise");
  }
}

TEST(SampleSurface, PointAttributesAreConsistent) {
  for (const char* name : {"bunny.obj", "spot_uv.obj"}) {
    const Mesh mesh = testing::load_data_mesh(name);
    for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise}) {
      const SurfacePoints pts = sample_surface(mesh, desc(m, 3000, 11));
      ASSERT_EQ(pts.size(), 3000u);
      EXPECT_EQ(pts.has_uv, mesh.has_uvs()) << name;
      EXPECT_EQ(pts.uv.size(), mesh.has_uvs() ? pts.size() : 0u);
      for (size_t i = 0; i < pts.size(); ++i) {
        const SurfacePoint p = pts[i];
        ASSERT_LT(p.triangle, mesh.triangles.size());
        if (i > 0) {
          ASSERT_LE(pts.triangle[i - 1], p.triangle) << "ordered by triangle";
        }
        const glm::uvec3 t = mesh.triangles[p.triangle];
        EXPECT_NEAR(p.bary.x + p.bary.y + p.bary.z, 1.0f, 1e-6f);
        EXPECT_GE(std::min({p.bary.x, p.bary.y, p.bary.z}), -1e-6f);
        const Vec3 q =
            p.bary.x * mesh.positions[t.x] + p.bary.y * mesh.positions[t.y] + p.bary.z * mesh.positions[t.z];
        EXPECT_LT(glm::length(q - p.position), 1e-6f * mesh.bounds().length());
        EXPECT_NEAR(glm::length(p.normal), 1.0f, 1e-5f);
        EXPECT_LT(glm::length(p.face_normal - mesh.face_normal(p.triangle)), 1e-5f);
        EXPECT_GT(glm::dot(p.normal, p.face_normal), 0.0f);  // smooth and face normals agree in side
        EXPECT_EQ(p.tilt, p.normal);                         // until compute_tilts
        if (mesh.has_uvs()) {
          const Vec2 uv = p.bary.x * mesh.uvs[t.x] + p.bary.y * mesh.uvs[t.y] + p.bary.z * mesh.uvs[t.z];
          EXPECT_LT(glm::length(uv - p.uv), 1e-5f);
        }
      }
    }
  }
}

TEST(SampleSurface, SameSeedSameOutputOtherSeedOtherOutput) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise}) {
    const SurfacePoints a = sample_surface(mesh, desc(m, 5000, 42));
    const SurfacePoints b = sample_surface(mesh, desc(m, 5000, 42));
    const SurfacePoints c = sample_surface(mesh, desc(m, 5000, 43));
    EXPECT_TRUE(identical(a, b));
    EXPECT_FALSE(same_bits(a.position, c.position));
  }
}

// Chunked generators and a sequential elimination: bit-identical on 1, 2 and 7 threads, with
// more points than one chunk so several chunks run at once.
TEST(SampleSurface, IdenticalOnAnyThreadCount) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  const int before = thread_count();
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise}) {
    set_thread_count(1);
    const SurfacePoints one = sample_surface(mesh, desc(m, 30000, 9));
    for (int threads : {2, 7}) {
      set_thread_count(threads);
      EXPECT_TRUE(identical(one, sample_surface(mesh, desc(m, 30000, 9)))) << threads << " threads";
    }
  }
  set_thread_count(before);
}

// Blue noise spreads the points: the smallest nearest-neighbour distance is far larger than with
// independent points and the spread (coefficient of variation) far smaller. Measured on the bunny
// at 10,230 points (docs/sampling.md): min 0.0175 vs 4.4e-5, cv 0.076 vs 0.53; the test asserts
// conservative factors at 4,000 points over three seeds.
TEST(SampleSurface, BlueNoiseBeatsRandomOnSpacing) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  const double area = mesh.surface_area();
  for (uint64_t seed : {1, 2, 3}) {
    const SpacingStats r =
        spacing_stats(sample_surface(mesh, desc(SamplingMethod::Random, 4000, seed)).position, area);
    const SpacingStats b =
        spacing_stats(sample_surface(mesh, desc(SamplingMethod::BlueNoise, 4000, seed)).position, area);
    EXPECT_GT(b.min, 20.0 * r.min) << "seed " << seed;
    EXPECT_GT(b.relative_min, 0.5) << "seed " << seed;
    EXPECT_LT(b.cv, 0.25 * r.cv) << "seed " << seed;
    EXPECT_LT(r.relative_min, 0.1) << "seed " << seed;
  }
}

TEST(SampleSurface, SmallAndRefusedCounts) {
  const Mesh mesh = testing::load_data_mesh("sphere.obj");
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise}) {
    EXPECT_EQ(sample_surface(mesh, desc(m, 1, 1)).size(), 1u);
    EXPECT_EQ(sample_surface(mesh, desc(m, 7, 1)).size(), 7u);
  }
  const size_t ceiling = memory_ceiling();
  set_memory_ceiling(size_t(64) << 20);
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::BlueNoise})
    EXPECT_THROW(sample_surface(mesh, desc(m, int64_t(1) << 28, 1)), MemoryLimitError);
  set_memory_ceiling(ceiling);
}

TEST(Spacing, MatchesBruteForce) {
  Rng rng(5);
  std::vector<Vec3> pts(3000);
  for (auto& p : pts) p = Vec3(rng.uniform(), rng.uniform() * 0.3f, rng.uniform() * 2.0f);
  pts.push_back(Vec3(40, 0, 0));  // an outlier far from the rest: the ring search must reach it
  pts.push_back(pts[10]);         // a duplicate: distance 0
  for (float cell : {0.005f, 0.05f, 1.0f}) {
    const std::vector<float> d = nearest_neighbour_distances(pts, cell);
    for (size_t i = 0; i < pts.size(); ++i) {
      float best = std::numeric_limits<float>::infinity();
      for (size_t j = 0; j < pts.size(); ++j)
        if (j != i) best = std::min(best, glm::length(pts[i] - pts[j]));
      ASSERT_FLOAT_EQ(d[i], best) << "point " << i << " cell " << cell;
    }
  }
  EXPECT_EQ(nearest_neighbour_distances(pts, 0.05f)[10], 0.0f);
}

}  // namespace
}  // namespace pelt
