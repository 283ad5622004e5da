// The BTF container: hemisphere interpolation, evaluation, the low-pass filter, .pbtf files.
#include <gtest/gtest.h>

#include <pelt/btf/btf.h>
#include <pelt/btf/hemisphere.h>
#include <pelt/btf/lowpass.h>
#include <pelt/btf/pbtf.h>
#include <pelt/btf/table.h>
#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/core/rng.h>

#include "testing.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace pelt {
namespace {

const bool kQuiet = (set_progress_quiet(true), true);

Vec3 random_hemi(Rng& r, float max_theta_deg = 90.0f) {
  const float t = radians(max_theta_deg) * r.uniform(), f = 2 * kPi * r.uniform();
  return Vec3(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t));
}

float interp(const DirWeights& w, const std::vector<float>& values) {
  float s = 0;
  for (int i = 0; i < w.count; ++i) s += w.weight[i] * values[w.index[i]];
  return s;
}

// The UBO2003 directions, their interpolator and a random value at each (drawn from r).
struct UboField {
  std::vector<HemiDirection> dirs = ubo2003_directions();
  HemisphereInterpolator interp{dirs};
  std::vector<float> values;
  explicit UboField(Rng& r) : values(dirs.size()) {
    for (float& v : values) v = r.uniform();
  }
};

// A BTF with values that differ in every texel, view, light and channel.
LowPassBtf make_btf(int k, std::vector<HemiDirection> views = ubo2003_directions(),
                    std::vector<HemiDirection> lights = ubo2003_directions()) {
  LowPassBtf b(std::move(views), std::move(lights), k);
  Rng r(7);
  for (float& v : b.data()) v = 0.05f + 0.9f * r.uniform();
  b.description = "test table";
  return b;
}

// Walks the light from `from` to `to` degrees at azimuth 30: the weights' total never rises and
// never drops by more than 0.02 a step of 0.05 degrees (a continuous fade). Returns the last total.
float expect_smooth_fade(const LowPassBtf& b, float from, float to) {
  float prev = 1.0f;
  for (float t = from; t < to; t += 0.05f) {
    const float s = b.light_weights(direction_from_angles(t, 30)).total();
    EXPECT_LE(s, prev + 1e-6f) << "theta " << t;
    EXPECT_LT(prev - s, 0.02f) << "theta " << t;
    prev = s;
  }
  return prev;
}

TEST(Hemisphere, UboSamplingHas81DirectionsInSixRings) {
  const auto d = ubo2003_directions();
  ASSERT_EQ(d.size(), 81u);
  EXPECT_EQ(d[0].theta_deg, 0);
  EXPECT_EQ(d[1].theta_deg, 15);
  EXPECT_EQ(d[2].phi_deg, 60);
  EXPECT_EQ(d.back().theta_deg, 75);
  EXPECT_EQ(d.back().phi_deg, 345);
}

TEST(Hemisphere, ExactAtSamples) {
  const auto d = ubo2003_directions();
  const HemisphereInterpolator h(d);
  for (size_t i = 0; i < d.size(); ++i) {
    const DirWeights w = h.weights(d[i].vector());
    float on = 0, off = 0;
    for (int c = 0; c < w.count; ++c) (w.index[c] == i ? on : off) += w.weight[c];
    EXPECT_NEAR(on, 1.0f, 1e-5f) << "sample " << i;
    EXPECT_NEAR(off, 0.0f, 1e-5f) << "sample " << i;
  }
}

TEST(Hemisphere, WeightsAreConvexAndBounded) {
  Rng r(3);
  const UboField f(r);
  const float lo = *std::min_element(f.values.begin(), f.values.end()),
              hi = *std::max_element(f.values.begin(), f.values.end());
  for (int i = 0; i < 20000; ++i) {
    const DirWeights w = f.interp.weights(random_hemi(r));
    ASSERT_GE(w.count, 1);
    ASSERT_LE(w.count, 3);
    float sum = 0;
    for (int c = 0; c < w.count; ++c) {
      ASSERT_GE(w.weight[c], 0.0f);
      ASSERT_LT(w.index[c], f.dirs.size());
      sum += w.weight[c];
    }
    ASSERT_NEAR(sum, 1.0f, 1e-5f);
    const float v = interp(w, f.values);
    ASSERT_GE(v, lo - 1e-6f);
    ASSERT_LE(v, hi + 1e-6f);
  }
}

TEST(Hemisphere, ContinuousIncludingTheBandAboveTheLastRing) {
  Rng r(11);
  const UboField f(r);
  // Piecewise linear on triangles no narrower than a few degrees: a step of 1e-4 rad moves the
  // value by far less than 0.01 (a jump between triangles would be of order 0.1 to 1).
  float worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a = random_hemi(r, 89.9f);
    Vec3 t, b;
    orthonormal_basis(a, t, b);
    const float ang = 2 * kPi * r.uniform();
    const Vec3 a2 = glm::normalize(a + 1e-4f * (std::cos(ang) * t + std::sin(ang) * b));
    worst = std::max(
        worst, std::abs(interp(f.interp.weights(a), f.values) - interp(f.interp.weights(a2), f.values)));
  }
  EXPECT_LT(worst, 0.01f);
  // Along a meridian through the hull clamp band (75..90 degrees) to the horizon.
  float prev = interp(f.interp.weights(direction_from_angles(70, 7)), f.values);
  for (float t = 70.01f; t <= 90.0f; t += 0.01f) {
    const float v = interp(f.interp.weights(direction_from_angles(t, 7)), f.values);
    EXPECT_LT(std::abs(v - prev), 0.01f) << "theta " << t;
    prev = v;
  }
}

TEST(Hemisphere, TriangulationIsDelaunayAndCoversTheHull) {
  // Random directions (not the symmetric UBO rings) plus the UBO set.
  for (int set = 0; set < 2; ++set) {
    std::vector<HemiDirection> d;
    if (set == 0) {
      d = ubo2003_directions();
    } else {
      Rng r(5);
      for (int i = 0; i < 60; ++i) d.push_back({80.0f * r.uniform(), 359.0f * r.uniform()});
    }
    const HemisphereInterpolator h(d);
    const auto& p = h.points();
    double area = 0;
    for (const auto& t : h.triangles()) {
      const glm::dvec2 a(p[t[0]]), b(p[t[1]]), c(p[t[2]]);
      const double det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      ASSERT_GT(det, 0) << "triangles are counter-clockwise";
      area += det / 2;
      // Circumcircle empty of the other points.
      const double d2 = 2 * det;
      const double ux = ((b.y - a.y) * (glm::dot(c, c) - glm::dot(a, a)) -
                         (c.y - a.y) * (glm::dot(b, b) - glm::dot(a, a))) /
                        -d2;
      const double uy = ((b.x - a.x) * (glm::dot(c, c) - glm::dot(a, a)) -
                         (c.x - a.x) * (glm::dot(b, b) - glm::dot(a, a))) /
                        d2;
      const glm::dvec2 centre(ux, uy);
      const double r2 = glm::dot(a - centre, a - centre);
      for (size_t q = 0; q < p.size(); ++q) {
        const glm::dvec2 x(p[q]);
        EXPECT_GE(glm::dot(x - centre, x - centre), r2 * (1 - 1e-5))
            << "point " << q << " in a circumcircle (set " << set << ")";
      }
    }
    // Monte Carlo: every point of the disc inside the hull is in exactly the weights of one
    // triangle; the triangle areas add up to the hull's area (convex polygon from Andrew's chain).
    std::vector<glm::dvec2> pts(p.begin(), p.end());
    std::sort(pts.begin(), pts.end(), [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    std::vector<glm::dvec2> hull;
    auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
      return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    for (int pass = 0; pass < 2; ++pass) {
      const size_t base = hull.size();
      for (size_t i = 0; i < pts.size(); ++i) {
        const glm::dvec2 q = pass == 0 ? pts[i] : pts[pts.size() - 1 - i];
        while (hull.size() >= base + 2 && cross(hull[hull.size() - 2], hull.back(), q) <= 0) hull.pop_back();
        hull.push_back(q);
      }
      hull.pop_back();
    }
    double hull_area = 0;
    for (size_t i = 0; i < hull.size(); ++i) {
      const auto a = hull[i], b = hull[(i + 1) % hull.size()];
      hull_area += (a.x * b.y - a.y * b.x) / 2;
    }
    EXPECT_NEAR(area, hull_area, 1e-6) << "set " << set;
  }
}

TEST(Hemisphere, DegenerateSets) {
  const HemisphereInterpolator one({{30, 40}});
  const DirWeights w1 = one.weights(direction_from_angles(80, 200));
  ASSERT_EQ(w1.count, 1);
  EXPECT_EQ(w1.index[0], 0);
  EXPECT_FLOAT_EQ(w1.weight[0], 1.0f);
  // Three directions on one line of the disc (phi 0 and 180 through the normal).
  const HemisphereInterpolator line({{30, 0}, {0, 0}, {30, 180}});
  const DirWeights w2 = line.weights(direction_from_angles(15, 0));
  float on0 = 0, on1 = 0;
  for (int i = 0; i < w2.count; ++i) {
    if (w2.index[i] == 0) on0 += w2.weight[i];
    if (w2.index[i] == 1) on1 += w2.weight[i];
  }
  EXPECT_NEAR(on0, 0.5f, 1e-5f);
  EXPECT_NEAR(on1, 0.5f, 1e-5f);
  const DirWeights w3 = line.weights(direction_from_angles(60, 180));  // beyond the end: clamped
  ASSERT_EQ(w3.count, 1);
  EXPECT_EQ(w3.index[0], 2);
}

TEST(LowPassBtf, EvalIsExactAtSamplesAndTexelCentres) {
  const LowPassBtf b = make_btf(3);
  for (int v : {0, 5, 40, 80}) {
    for (int l : {0, 17, 62, 80}) {
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
          const Vec2 uv((i + 0.5f) / 3, (j + 0.5f) / 3);
          const Vec3 got = b.eval(uv, b.views()[v].vector(), b.lights()[l].vector());
          const Vec3 want = b.sample(i, j, v, l);
          EXPECT_NEAR(got.x, want.x, 1e-5f);
          EXPECT_NEAR(got.y, want.y, 1e-5f);
          EXPECT_NEAR(got.z, want.z, 1e-5f);
        }
      }
    }
  }
}

TEST(LowPassBtf, EvalIsBoundedWrapsAndHandlesTheHorizon) {
  const LowPassBtf b = make_btf(2);
  const float lo = *std::min_element(b.data().begin(), b.data().end());
  const float hi = *std::max_element(b.data().begin(), b.data().end());
  Rng r(9);
  for (int i = 0; i < 5000; ++i) {
    const Vec2 uv(4 * r.uniform() - 2, 4 * r.uniform() - 2);
    const Vec3 v = random_hemi(r), l = random_hemi(r, 75.0f);
    const Vec3 c = b.eval(uv, v, l);
    for (int ch = 0; ch < 3; ++ch) {
      ASSERT_GE(c[ch], lo - 1e-5f);
      ASSERT_LE(c[ch], hi + 1e-5f);
    }
    const Vec3 c2 = b.eval(uv + Vec2(1, -3), v, l);  // tiles
    ASSERT_NEAR(c.x, c2.x, 1e-4f);
    ASSERT_NEAR(c.z, c2.z, 1e-4f);
  }
  const Vec3 l = direction_from_angles(30, 10);
  // View below the horizon: the horizon direction with the same azimuth.
  const Vec3 below = b.eval(Vec2(0.3f, 0.6f), direction_from_angles(120, 40), l);
  const Vec3 at = b.eval(Vec2(0.3f, 0.6f), direction_from_angles(90, 40), l);
  EXPECT_NEAR(below.x, at.x, 1e-5f);
  EXPECT_NEAR(below.y, at.y, 1e-5f);
  EXPECT_GT(at.x, 0.0f);
  // Light below the horizon: no light; fading continuously to it above the last sampled ring.
  EXPECT_EQ(b.light_weights(direction_from_angles(100, 0)).count, 0);
  EXPECT_LT(glm::length(b.eval(Vec2(0.3f, 0.6f), direction_from_angles(20, 0), direction_from_angles(90, 0))),
            1e-6f);
  EXPECT_EQ(b.eval(Vec2(0.3f, 0.6f), direction_from_angles(20, 0), Vec3(1, 0, 0)), Vec3(0.0f));
  const DirWeights at75 = b.light_weights(direction_from_angles(75, 30));
  EXPECT_NEAR(at75.total(), 1.0f, 1e-5f);  // no fade at or above the last ring
  EXPECT_FLOAT_EQ(b.light_fade_start_deg(), 75.0f);
  const float prev = expect_smooth_fade(b, 75.0f, 90.0f);
  EXPECT_LT(prev, 0.01f);
}

// btf.below_horizon_deg: the fade from the last ring runs on to that depth below the horizon,
// continuously and monotonically, looked up at the horizon with the light's azimuth; nothing
// deeper; 0 keeps the fade ending at the horizon.
TEST(LowPassBtf, LightBelowTheHorizonFadesOutAtTheSetDepth) {
  LowPassBtf b = make_btf(2);
  b.set_light_below_horizon_deg(20.0f);
  EXPECT_FLOAT_EQ(b.light_below_horizon_deg(), 20.0f);
  const Vec2 uv(0.3f, 0.6f);
  const Vec3 v = direction_from_angles(20, 0);
  EXPECT_GT(b.light_weights(direction_from_angles(90, 30)).total(), 0.05f);  // the horizon: lit
  EXPECT_GT(b.light_weights(direction_from_angles(100, 30)).total(), 0.0f);
  EXPECT_EQ(b.light_weights(direction_from_angles(110.5f, 30)).count, 0);
  const float prev = expect_smooth_fade(b, 75.0f, 111.0f);
  EXPECT_LT(prev, 1e-3f);
  // Below the horizon the light is looked up at the horizon, scaled by the fade.
  const DirWeights h = b.light_weights(direction_from_angles(90, 30)),
                   d = b.light_weights(direction_from_angles(100, 30));
  const Vec3 at = b.eval(b.texel_weights(uv), b.view_weights(v), h);
  const Vec3 below = b.eval(b.texel_weights(uv), b.view_weights(v), d);
  EXPECT_NEAR(below.x / at.x, d.total() / h.total(), 1e-4f);
  b.set_light_below_horizon_deg(0.0f);
  EXPECT_EQ(b.light_weights(direction_from_angles(90.5f, 30)).count, 0);
}

// A set that samples lights below the horizon (virtual acquisition: rings at 100 and 110
// degrees) is looked up where the light is, exact at those samples; the fade runs from the
// deepest ring to the deeper of 90 + below_horizon_deg and that ring + kMeasuredFadeDeg.
TEST(LowPassBtf, LightsSampledBelowTheHorizonAreLookedUpThere) {
  std::vector<HemiDirection> lights = ubo2003_directions();
  for (float t : {90.0f, 100.0f, 110.0f})
    for (int i = 0; i < 24; ++i) lights.push_back(HemiDirection{t, 15.0f * float(i)});
  LowPassBtf b(ubo2003_directions(), lights, 1);
  // Value = 1 + theta / 100 of the light: a lookup's value tells where it was looked up.
  for (size_t v = 0; v < b.views().size(); ++v)
    for (size_t l = 0; l < lights.size(); ++l)
      for (int c = 0; c < 3; ++c)
        b.data()[(v * lights.size() + l) * 3 + size_t(c)] = 1 + lights[l].theta_deg / 100;
  EXPECT_TRUE(b.lights_below_horizon());
  EXPECT_FLOAT_EQ(b.light_fade_start_deg(), 110.0f);
  EXPECT_FLOAT_EQ(b.light_fade_end_deg(), 120.0f);
  const Vec3 v = direction_from_angles(30, 0);
  for (float t : {100.0f, 110.0f}) {
    const DirWeights w = b.light_weights(direction_from_angles(t, 45));
    EXPECT_NEAR(w.total(), 1.0f, 1e-5f) << t;
    EXPECT_NEAR(b.eval(Vec2(0.5f), b.view_weights(v), w).x, 1 + t / 100, 1e-4f) << t;
  }
  // Between the rings: between their values (not the horizon's).
  EXPECT_NEAR(b.eval(Vec2(0.5f), b.view_weights(v), b.light_weights(direction_from_angles(105, 45))).x, 2.05f,
              2e-3f);
  expect_smooth_fade(b, 110.0f, 121.0f);
  EXPECT_EQ(b.light_weights(direction_from_angles(120.5f, 30)).count, 0);
  // A scene's depth further than that moves the end.
  b.set_light_below_horizon_deg(40.0f);
  EXPECT_FLOAT_EQ(b.light_fade_end_deg(), 130.0f);
  EXPECT_GT(b.light_weights(direction_from_angles(125, 30)).total(), 0.0f);
  // Views stay clamped to the horizon.
  EXPECT_EQ(b.view_weights(direction_from_angles(120, 40)).index[0],
            b.view_weights(direction_from_angles(90, 40)).index[0]);
}

TEST(LowPassBtf, SplitEvaluationMatchesDirect) {
  const LowPassBtf b = make_btf(4);
  Rng r(2);
  for (int i = 0; i < 200; ++i) {
    const Vec2 uv(r.uniform(), r.uniform());
    const Vec3 v = random_hemi(r), l = random_hemi(r);
    const Vec3 a = b.eval(uv, v, l);
    const Vec3 c = b.eval(b.texel_weights(uv), b.view_weights(v), b.light_weights(l));
    EXPECT_EQ(a, c);
  }
}

TEST(Lowpass, PreservesTheMeanAtEveryK) {
  Rng r(4);
  for (const auto [w, h, k] : {std::array{16, 16, 1}, std::array{16, 16, 4}, std::array{37, 23, 3},
                               std::array{5, 7, 5}, std::array{64, 48, 2}}) {
    Image img(w, h, 3);
    glm::dvec3 mean(0.0);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = r.uniform() * (c + 1);
        mean += glm::dvec3(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2));
      }
    }
    mean /= double(w * h);
    const std::vector<Vec3> out = lowpass_image(img, k);
    ASSERT_EQ(out.size(), size_t(k * k));
    glm::dvec3 m(0.0);
    for (const Vec3& v : out) m += glm::dvec3(v);
    m /= double(k * k);
    EXPECT_NEAR(m.x, mean.x, 1e-5 * 1) << w << "x" << h << " K=" << k;
    EXPECT_NEAR(m.y, mean.y, 1e-5 * 2);
    EXPECT_NEAR(m.z, mean.z, 1e-5 * 3);
  }
}

TEST(Lowpass, KeepsConstantsAndOrientation) {
  Image flat(12, 12, 3, 0.25f);
  for (const Vec3& v : lowpass_image(flat, 3)) EXPECT_NEAR(v.y, 0.25f, 1e-6f);
  // Bright top half: with v up, texel row j = 1 (the top) is the bright one; left/right equal.
  Image top(16, 16, 1, 0.0f);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 16; ++x) top.at(x, y, 0) = 1.0f;
  }
  const std::vector<Vec3> t = lowpass_image(top, 2);
  EXPECT_GT(t[2].x, 0.6f);  // (i 0, j 1)
  EXPECT_LT(t[0].x, 0.4f);  // (i 0, j 0)
  EXPECT_NEAR(t[2].x, t[3].x, 1e-6f);
  EXPECT_NEAR(t[0].x + t[2].x, 1.0f, 1e-5f);
  // A fine checkerboard (frequency above what 4 texels hold) is filtered to its mean.
  Image check(32, 32, 3);
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      for (int c = 0; c < 3; ++c) check.at(x, y, c) = float((x + y) % 2);
    }
  }
  for (const Vec3& v : lowpass_image(check, 4)) EXPECT_NEAR(v.x, 0.5f, 1e-4f);
}

TEST(Pbtf, RoundTripFloat32IsExact) {
  const LowPassBtf b = make_btf(2);
  const LowPassBtf c = decode_pbtf(encode_pbtf(b, PbtfPrecision::Float), "x.pbtf");
  ASSERT_EQ(c.view_count(), 81);
  ASSERT_EQ(c.light_count(), 81);
  ASSERT_EQ(c.k(), 2);
  EXPECT_EQ(c.data(), b.data());
  EXPECT_EQ(c.description, "test table");
  for (int i = 0; i < 81; ++i) {
    EXPECT_EQ(c.views()[i].theta_deg, b.views()[i].theta_deg);
    EXPECT_EQ(c.lights()[i].phi_deg, b.lights()[i].phi_deg);
  }
}

TEST(Pbtf, RoundTripHalfThroughAFile) {
  testing::TempDir tmp;
  // One light below the horizon: lights are stored to 150 degrees.
  const std::vector<HemiDirection> v{{0, 0}, {40, 90}, {40, 270}}, l{{10, 0}, {50, 120}, {50, 240}, {105, 0}};
  LowPassBtf b = make_btf(3, v, l);
  b.data()[5] = 1234.5f;  // above 1: highlights survive float16
  b.data()[6] = 0.0f;
  write_pbtf(tmp / "t.pbtf", b);
  PbtfInfo info;
  const LowPassBtf c = read_pbtf(tmp / "t.pbtf", &info);
  EXPECT_EQ(info.precision, PbtfPrecision::Half);
  EXPECT_EQ(info.data_bytes, b.data().size() * 2);
  EXPECT_EQ(info.file_bytes, 64 + 8 * 7 + b.description.size() + b.data().size() * 2);
  ASSERT_EQ(c.data().size(), b.data().size());
  for (size_t i = 0; i < b.data().size(); ++i) {
    EXPECT_NEAR(c.data()[i], b.data()[i], std::abs(b.data()[i]) * (1.0f / 2048) + 1e-7f) << i;
  }
  EXPECT_EQ(c.data()[6], 0.0f);
  EXPECT_EQ(c.views()[1].phi_deg, 90.0f);
  EXPECT_EQ(c.lights()[3].theta_deg, 105.0f);
  EXPECT_TRUE(c.lights_below_horizon());
}

TEST(Pbtf, HalfConversion) {
  EXPECT_EQ(float_to_half(1.0f), 0x3c00);
  EXPECT_EQ(float_to_half(-2.0f), 0xc000);
  EXPECT_EQ(float_to_half(65504.0f), 0x7bff);
  EXPECT_EQ(float_to_half(1e6f), 0x7c00);
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -14)), 0x0400);
  EXPECT_EQ(float_to_half(0.0f), 0x0000);
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3c00);      // tie: to even
  EXPECT_EQ(float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02);  // tie: to even (up)
  for (uint32_t h = 0; h < 0x7c00; ++h) ASSERT_EQ(float_to_half(half_to_float(uint16_t(h))), h);
  EXPECT_TRUE(std::isinf(half_to_float(0x7c00)));
}

TEST(Pbtf, RefusesGarbageWithClearMessages) {
  const LowPassBtf b = make_btf(1, {{0, 0}, {45, 0}, {45, 180}}, {{0, 0}, {60, 90}, {60, 270}});
  const std::string good = encode_pbtf(b, PbtfPrecision::Half);
  auto message = [](const std::string& bytes) {
    try {
      decode_pbtf(bytes, "f.pbtf");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto rehash = [](std::string s) {
    const uint32_t c = crc32_of(s.data(), 60);
    for (int i = 0; i < 4; ++i) s[size_t(60 + i)] = char((c >> (8 * i)) & 0xff);
    return s;
  };
  auto patch32 = [&](std::string s, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) s[at + size_t(i)] = char((v >> (8 * i)) & 0xff);
    return rehash(s);
  };
  EXPECT_EQ(message(good), "accepted");
  EXPECT_EQ(message("PNG not a btf at all, but long enough to hold a header of sixty-four bytes......"),
            "f.pbtf: not a .pbtf file (wrong magic bytes)");
  EXPECT_EQ(message(""), "f.pbtf: not a .pbtf file (wrong magic bytes, file too short)");
  EXPECT_EQ(message(good.substr(0, 40)), "f.pbtf: truncated: 40 bytes, shorter than the 64-byte header");
  EXPECT_EQ(message(patch32(good, 8, 7)), "f.pbtf: unsupported .pbtf version 7 (this pelt reads version 1)");
  std::string bad_header = good;
  bad_header[20] = char(bad_header[20] + 1);
  EXPECT_NE(message(bad_header).find("f.pbtf: header checksum mismatch"), std::string::npos)
      << message(bad_header);
  EXPECT_EQ(message(patch32(good, 20, 1000000)), "f.pbtf: absurd view count 1000000 (expected 1 to 4096)");
  EXPECT_EQ(message(patch32(good, 28, 0)), "f.pbtf: absurd texel grid size K 0 (expected 1 to 4096)");
  EXPECT_EQ(message(patch32(good, 16, 6)), "f.pbtf: unknown flags 0x00000006");
  EXPECT_NE(message(patch32(good, 40, 12)).find("f.pbtf: data size 12 does not match 3 views x 3 lights"),
            std::string::npos);
  EXPECT_EQ(message(good.substr(0, good.size() - 3)),
            "f.pbtf: truncated: " + std::to_string(good.size() - 3) + " bytes, the header promises " +
                std::to_string(good.size()));
  EXPECT_EQ(message(good + "xy"), "f.pbtf: 2 unexpected bytes after the data");
  std::string flipped = good;
  flipped[flipped.size() - 5] ^= 0x10;
  EXPECT_NE(message(flipped).find("f.pbtf: data checksum mismatch (stored 0x"), std::string::npos)
      << message(flipped);
  // A direction out of range, with a consistent checksum, is still refused.
  std::string far = good;
  const float t = 95.0f;
  uint32_t tv;
  std::memcpy(&tv, &t, 4);
  for (int i = 0; i < 4; ++i) far[size_t(64 + 8 + i)] = char((tv >> (8 * i)) & 0xff);
  const uint32_t c = crc32_of(far.data() + 64, far.size() - 64);
  far = patch32(far, 48, c);
  EXPECT_NE(message(far).find("f.pbtf: view direction 1 (theta 95, phi 0)"), std::string::npos)
      << message(far);
}

TEST(Pbtf, EverySingleByteCorruptionAndTruncationIsRefused) {
  const LowPassBtf b = make_btf(2, {{0, 0}, {45, 0}}, {{0, 0}, {60, 90}, {60, 270}});
  const std::string good = encode_pbtf(b, PbtfPrecision::Half);
  for (size_t i = 0; i < good.size(); ++i) {
    for (const unsigned char x : {0x01, 0x80, 0xff}) {
      std::string bad = good;
      bad[i] = char(uint8_t(bad[i]) ^ x);
      EXPECT_THROW(decode_pbtf(bad, "f.pbtf"), InputError) << "byte " << i;
    }
  }
  for (size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(decode_pbtf(good.substr(0, n), "f.pbtf"), InputError) << n;
}

TEST(Pbtf, RefusesAMissingFileAndValuesBeyondHalf) {
  testing::TempDir tmp;
  EXPECT_THROW(read_pbtf(tmp / "none.pbtf"), InputError);
  LowPassBtf b = make_btf(1, {{0, 0}}, {{0, 0}});
  b.data()[0] = 1e6f;
  try {
    encode_pbtf(b, PbtfPrecision::Half, "o.pbtf");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("o.pbtf: BTF value 1000000"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(encode_pbtf(b, PbtfPrecision::Float));
}

TEST(Table, OneCellPerPairWithRingSeparators) {
  const LowPassBtf b = make_btf(2, {{0, 0}, {45, 0}, {45, 180}}, {{0, 0}, {60, 90}});
  const Image img = btf_table_image(b, 4, 1.0f);
  EXPECT_EQ(img.width(), 2 * 4 + 1);
  EXPECT_EQ(img.height(), 3 * 4 + 1);
  // Cell (view 1, light 1) starts at x = 4 + 1, y = 4 + 1; its top-left pixel is texel (0, K-1).
  EXPECT_FLOAT_EQ(img.at(5, 5, 0), b.sample(0, 1, 1, 1).x);
  EXPECT_FLOAT_EQ(img.at(5 + 3, 5 + 3, 2), b.sample(1, 0, 1, 1).z);
}

}  // namespace
}  // namespace pelt

namespace pelt {

TEST(Hemisphere, DiscPointFollowsTheEqualAngleMap) {
  // disc_point uses its own atan2: the radius must be θ / 90° to float precision everywhere,
  // including below the horizon (radius > 1) and at the poles.
  Rng r(21);
  for (int i = 0; i < 100000; ++i) {
    const float theta = 180.0f * r.uniform(), phi = 360.0f * r.uniform();
    const Vec3 d = direction_from_angles(theta, phi) * (0.1f + 3.0f * r.uniform());
    const Vec2 p = disc_point(d);
    const double want =
        std::atan2(std::hypot(double(d.x), double(d.y)), double(d.z)) / (std::numbers::pi / 2);
    ASSERT_NEAR(glm::length(p), want, 1e-6) << theta << " " << phi;
    if (glm::length(p) > 1e-3f) {
      ASSERT_NEAR(std::atan2(p.y, p.x), std::atan2(d.y, d.x), 1e-4) << theta << " " << phi;
    }
  }
  EXPECT_EQ(disc_point(Vec3(0, 0, 1)), Vec2(0, 0));
  EXPECT_NEAR(glm::length(disc_point(Vec3(1, 0, 0))), 1.0f, 1e-6f);
}

}  // namespace pelt
