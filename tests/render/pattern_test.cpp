#include <pelt/core/parallel.h>
#include <pelt/core/rng.h>
#include <pelt/render/micropolygons.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>

#include "ortho_camera.h"
#include "pattern_raster.h"

namespace pelt {
namespace {

// A strand-like test texture: an opaque stripe narrowing toward the tip, soft edges.
struct StripeSampler {
  struct Fetcher {
    int image;
    void operator()(float u, float v, float, float& ga, float& a) const {
      const float half = 0.35f * (1.0f - 0.7f * v);
      const float d = std::abs(u - 0.5f);
      a = std::clamp((half - d) / 0.15f + 0.5f, 0.0f, 1.0f);
      ga = a * (0.2f + 0.8f * v + 0.01f * float(image));
    }
  };
  Fetcher prepare(const Micropolygon& m) const { return {m.images.image[0]}; }
};

struct FixedSelector : ViewSelector {
  ImageChoice select(const Vec3&, const Vec3& t, const Vec3& v) const override {
    ImageChoice c;
    c.image[0] = uint16_t(angle_between(t, v) * 3);
    return c;
  }
};

Camera test_camera(int w, int h, Vec3 eye = Vec3(0.3f, 0.4f, 3.0f)) {
  CameraDesc d;
  d.eye = eye;
  d.target = Vec3(0);
  Bounds b;
  b.extend(Vec3(-1)), b.extend(Vec3(1));
  return make_camera(d, b, w, h);
}

// Random overlapping micropolygons on a sphere of radius 0.8.
std::vector<Micropolygon> random_mps(const Camera& cam, size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> p(n), nn(n), t(n);
  for (size_t i = 0; i < n; ++i) {
    Vec3 d(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1);
    d = normalize_or(d, Vec3(0, 0, 1));
    p[i] = 0.8f * d;
    nn[i] = d;
    Vec3 tan, bit;
    orthonormal_basis(d, tan, bit);
    t[i] = glm::normalize(0.5f * d + tan);
  }
  MicropolygonParams prm;
  prm.height = 0.25f, prm.width = 0.12f;
  prm.cull_backfacing = false;
  std::vector<Micropolygon> out;
  build_micropolygons(p.data(), nn.data(), t.data(), n, cam, prm, FixedSelector(), out);
  return out;
}

Image render(const Camera& cam, const std::vector<Micropolygon>& mps, PatternParams s = {},
             const Vec3* tints = nullptr) {
  PatternScratch scratch;
  Image out;
  pattern_pass(cam, mps, StripeSampler(), tints, nullptr, s, scratch, out);
  return out;
}

}  // namespace

TEST(Pattern, OneQuadFillsExactlyTheExpectedPixels) {
  // Orthographic camera whose pixels are 0.1 world units; a fully opaque quad 0.4 x 0.3 aligned
  // to pixel edges covers exactly 4 x 3 pixels, in every layer.
  const Camera cam = testing::ortho_camera(5.0f, 1.6f, 16);  // 16 pixels of 0.1
  Micropolygon m;
  const Vec3 o(-0.4f, -0.1f, 0);  // pixel edges: x = -0.8 + 0.1 i, y = 0.8 - 0.1 j
  m.corner[0] = o, m.corner[1] = o + Vec3(0.4f, 0, 0), m.corner[2] = o + Vec3(0.4f, 0.3f, 0),
  m.corner[3] = o + Vec3(0, 0.3f, 0);
  struct Opaque {
    struct Fetcher {
      void operator()(float, float, float, float& ga, float& a) const { ga = 0.5f, a = 1.0f; }
    };
    Fetcher prepare(const Micropolygon&) const { return {}; }
  };
  PatternScratch scratch;
  Image out;
  pattern_pass(cam, {m}, Opaque(), nullptr, nullptr, PatternParams{}, scratch, out);
  int covered = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const bool in = x >= 4 && x < 8 && y >= 6 && y < 9;
      EXPECT_EQ(out.at(x, y, 1), in ? 1.0f : 0.0f) << x << "," << y;
      covered += out.at(x, y, 1) > 0;
      if (in) {
        EXPECT_EQ(out.at(x, y, 0), 0.5f);
      }
    }
  EXPECT_EQ(covered, 12);
}

TEST(Pattern, DrawOrderDoesNotMatterBitForBit) {
  const Camera cam = test_camera(96, 80);
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    auto mps = random_mps(cam, 600, seed);
    const Image ref = render(cam, mps);
    Rng rng(seed * 77);
    for (size_t i = mps.size(); i > 1; --i) std::swap(mps[i - 1], mps[rng.below(uint32_t(i))]);
    const Image shuffled = render(cam, mps);
    ASSERT_EQ(ref.data(), shuffled.data()) << "seed " << seed;
  }
}

TEST(Pattern, SingleTraversalEqualsKSeparatePasses) {
  const Camera cam = test_camera(128, 96);
  const auto mps = random_mps(cam, 2000, 3);
  PatternParams one, many;
  many.single_traversal = false;
  const Image a = render(cam, mps, one), b = render(cam, mps, many);
  EXPECT_EQ(a.data(), b.data());
  // Thresholds in any order, repeated: the single traversal's early depth test compares with the
  // layer of the largest threshold only, wherever it is.
  for (const std::vector<float>& thr : {std::vector<float>{0.6f, 0.2f, 0.45f, 0.2f}, {0.3f, 0.7f, 0.5f}}) {
    one.thresholds = many.thresholds = thr;
    EXPECT_EQ(render(cam, mps, one).data(), render(cam, mps, many).data());
  }
  one.thresholds = many.thresholds = PatternParams{}.thresholds;
  // And the K-pass result equals the average of K single-threshold renders.
  Image avg(128, 96, 2);
  for (float thr : one.thresholds) {
    PatternParams s;
    s.thresholds = {thr};
    const Image layer = render(cam, mps, s);
    for (size_t i = 0; i < layer.pixel_count(); ++i) {
      avg.data()[i * 2] += layer.data()[i * 2] * layer.data()[i * 2 + 1];
      avg.data()[i * 2 + 1] += layer.data()[i * 2 + 1] / 3.0f;
    }
  }
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    const float cov = a.data()[i * 2 + 1];
    ASSERT_NEAR(cov, avg.data()[i * 2 + 1], 1e-6f);
    ASSERT_NEAR(a.data()[i * 2] * cov * 3.0f, avg.data()[i * 2], 1e-5f);
  }
}

TEST(Pattern, IdenticalOnAnyThreadCountAndTileSize) {
  const Camera cam = test_camera(200, 150);
  const auto mps = random_mps(cam, 3000, 9);
  set_thread_count(1);
  const Image a = render(cam, mps);
  set_thread_count(2);
  const Image b = render(cam, mps);
  PatternParams s;
  s.tile_size = 16;
  const Image c = render(cam, mps, s);
  set_thread_count(0);
  EXPECT_EQ(a.data(), b.data());
  EXPECT_EQ(a.data(), c.data());
}

TEST(Pattern, BodyBetweenStrandsIsTheBaseGray) {
  // A prepass body over the left part of the image, behind the micropolygons (depth 0.99):
  // pixels only the body covers take the base gray, with coverage 1, whether or not a
  // micropolygon's box covers them (their layers are then skipped), on any tile size. (With
  // 0.5, the mean of three equal layers is the value itself, bit for bit.)
  const Camera cam = test_camera(200, 150);
  const auto mps = random_mps(cam, 400, 5);
  Image prepass(200, 150, 1, std::numeric_limits<float>::infinity());
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 120; ++x) prepass.at(x, y, 0) = 0.99f;
  auto draw = [&](int tile_size, bool single) {
    PatternParams s;
    s.base_gray = 0.5f;
    s.tile_size = tile_size;
    s.single_traversal = single;
    PatternScratch scratch;
    Image out;
    pattern_pass(cam, mps, StripeSampler(), nullptr, &prepass, s, scratch, out);
    return out;
  };
  const Image a = draw(64, true);
  EXPECT_EQ(a.data(), draw(16, true).data());
  EXPECT_EQ(a.data(), draw(64, false).data());
  const Image none = render(cam, mps);  // no prepass: coverage 0 wherever no layer drew
  int body_only = 0;
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 200; ++x) {
      if (none.at(x, y, 1) != 0.0f) continue;
      const bool body = x < 120;
      EXPECT_EQ(a.at(x, y, 0), body ? 0.5f : 0.0f) << x << "," << y;
      EXPECT_EQ(a.at(x, y, 1), body ? 1.0f : 0.0f) << x << "," << y;
      body_only += body;
    }
  EXPECT_GT(body_only, 1000);
}

TEST(Pattern, TintsGiveColouredLayer) {
  const Camera cam = test_camera(64, 64);
  const auto mps = random_mps(cam, 300, 4);
  std::vector<Vec3> tints(300, Vec3(1.0f, 0.5f, 0.25f));
  const Image gray = render(cam, mps);
  const Image rgb = render(cam, mps, {}, tints.data());
  ASSERT_EQ(rgb.channels(), 4);
  for (size_t i = 0; i < gray.pixel_count(); ++i) {
    ASSERT_EQ(rgb.data()[i * 4 + 3], gray.data()[i * 2 + 1]);
    ASSERT_NEAR(rgb.data()[i * 4 + 1], 0.5f * gray.data()[i * 2], 1e-6f);
  }
}

TEST(Micropolygon, ApparentHeightIsLAndEdgesArePerpendicular) {
  Rng rng(11);
  const float L = 0.1f, W = 0.05f, sw = radians(20), bl = radians(5);
  for (int i = 0; i < 20000; ++i) {
    auto rand_dir = [&] {
      return normalize_or(Vec3(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1),
                          Vec3(0, 0, 1));
    };
    const Vec3 n = rand_dir(), t = rand_dir(), v = rand_dir();
    const MicropolygonFrame f = micropolygon_frame(n, t, v, L, W, sw, bl, Vec3(1, 0, 0));
    ASSERT_TRUE(all_finite(f.pv) && all_finite(f.ph));
    const Vec3 apparent = f.pv - glm::dot(f.pv, v) * v;
    ASSERT_NEAR(glm::length(apparent), L, 1e-4f);
    ASSERT_NEAR(glm::length(f.ph), W, 1e-5f);
    ASSERT_NEAR(glm::dot(f.ph, v), 0, 1e-4f);
    ASSERT_NEAR(glm::dot(f.ph, f.pv), 0, 1e-4f);
    if (angle_between(t, v) > sw + bl && angle_between(t, v) < kPi - sw - bl) {
      ASSERT_NEAR(glm::length(glm::cross(f.pv, t)), 0, 1e-4f) << "first rule: pv along t";
    }
  }
}

TEST(Micropolygon, DegenerateViewsGiveFiniteFrames) {
  const Vec3 dirs[] = {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0), glm::normalize(Vec3(1, 1, 1))};
  for (const Vec3& n : dirs)
    for (const Vec3& t : dirs)
      for (const Vec3& v : dirs)
        for (const Vec3& r : {Vec3(1, 0, 0), Vec3(0, 0, 1)}) {
          const MicropolygonFrame f = micropolygon_frame(n, t, v, 1, 0.5f, radians(20), radians(5), r);
          ASSERT_TRUE(all_finite(f.pv) && all_finite(f.ph));
          EXPECT_NEAR(glm::length(f.pv - glm::dot(f.pv, v) * v), 1, 1e-4f);
          EXPECT_NEAR(glm::length(f.ph), 0.5f, 1e-4f);
        }
}

TEST(Micropolygon, ContinuousAcrossTheRuleSwitch) {
  // Sweep the view through the switch angle in small steps: the corners move by an amount that
  // shrinks with the step (no jump), measured against a jump of the unblended rules.
  const Vec3 n(0, 0, 1);
  const Vec3 t = glm::normalize(Vec3(1, 0, 0.6f));
  const float sw = radians(20), bl = radians(5);
  auto frame_at = [&](float alpha, float blend) {
    // v at angle alpha from t, in the plane of t and y.
    const Vec3 side(0, 1, 0);
    const Vec3 v = std::cos(alpha) * t + std::sin(alpha) * side;
    return micropolygon_frame(n, t, v, 1, 0.5f, sw, blend, Vec3(1, 0, 0));
  };
  auto max_step = [&](float step_deg) {
    float m = 0;
    const float step = radians(step_deg);
    for (float a = sw - radians(2); a < sw + bl + radians(2); a += step) {
      const auto f0 = frame_at(a, bl), f1 = frame_at(a + step, bl);
      m = std::max(m, glm::length(f1.pv - f0.pv) + glm::length(f1.ph - f0.ph));
    }
    return m;
  };
  const float coarse = max_step(0.05f), fine = max_step(0.005f);
  const auto j0 = frame_at(sw - 1e-4f, 0), j1 = frame_at(sw + 1e-4f, 0);
  const float jump = glm::length(j1.pv - j0.pv) + glm::length(j1.ph - j0.ph);
  EXPECT_GT(jump, 0.3f) << "without the blend the rules jump";
  EXPECT_LT(coarse, jump / 10) << "with the blend, small view steps make small moves";
  EXPECT_LT(fine, coarse * 0.2f) << "and the moves shrink with the step: continuous";
}

TEST(Micropolygon, NoNanOrHoleForViewsOverTheSphere) {
  // A sphere of points seen from many directions: every frame finite, and the pattern covers
  // the sphere's centre pixel from every view (no hole).
  for (int k = 0; k < 26; ++k) {
    const float az = float(k) * 0.7f, el = std::asin(float(k) / 13.0f - 1.0f + 0.01f);
    const Vec3 eye = 3.0f * Vec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    CameraDesc d;
    d.eye = eye, d.target = Vec3(0);
    d.up = std::abs(el) > 1.4f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    Bounds b;
    b.extend(Vec3(-1)), b.extend(Vec3(1));
    const Camera cam = make_camera(d, b, 64, 64);
    const auto mps = random_mps(cam, 4000, 2);
    for (const auto& m : mps)
      for (const Vec3& c : m.corner) ASSERT_TRUE(all_finite(c));
    const Image img = render(cam, mps);
    for (float v : img.data()) ASSERT_TRUE(std::isfinite(v));
    EXPECT_GT(img.at(32, 32, 1), 0.0f) << "view " << k;
  }
}

}  // namespace pelt

// The pattern pass's stages, one at a time (pattern_raster.h).
namespace pelt {
namespace {

struct OpaqueSampler {
  struct Fetcher {
    void operator()(float, float, float, float& ga, float& a) const { ga = 0.5f, a = 1.0f; }
  };
  Fetcher prepare(const Micropolygon&) const { return {}; }
};
static_assert(PatternSampler<OpaqueSampler> && !CroppingSampler<OpaqueSampler>);
static_assert(!BatchFetcher<OpaqueSampler::Fetcher> && !LaneFetcher<OpaqueSampler::Fetcher>);

// A 16 x 16 orthographic view whose pixels are 0.1 world units, and the quad covering pixels
// [4, 8) x [6, 9) (see OneQuadFillsExactlyTheExpectedPixels).
Camera pixel_camera() {
  return testing::ortho_camera(5.0f, 1.6f, 16);
}
Micropolygon pixel_quad() {
  Micropolygon m;
  const Vec3 o(-0.4f, -0.1f, 0);
  m.corner[0] = o, m.corner[1] = o + Vec3(0.4f, 0, 0), m.corner[2] = o + Vec3(0.4f, 0.3f, 0),
  m.corner[3] = o + Vec3(0, 0.3f, 0);
  return m;
}

}  // namespace

TEST(PatternStages, ProjectQuadGivesThePixelBoundsOrRefusesANearPlaneCrossing) {
  using namespace pattern_detail;
  const Camera cam = pixel_camera();
  PatternScratch::Quad q;
  ASSERT_TRUE(project_quad(cam, pixel_quad(), OpaqueSampler(), 0.4f, q));
  EXPECT_EQ(q.bounds.x0, 4);
  EXPECT_EQ(q.bounds.x1, 8);
  EXPECT_EQ(q.bounds.y0, 6);
  EXPECT_EQ(q.bounds.y1, 9);
  EXPECT_EQ(q.u0, 0.0f);
  EXPECT_EQ(q.du, 1.0f);
  // In perspective, a quad reaching from in front of the eye (z = 3) to behind it.
  const Camera persp = test_camera(64, 64, Vec3(0, 0, 3));
  Micropolygon behind = pixel_quad();
  behind.corner[2].z = behind.corner[3].z = 6.0f;
  EXPECT_FALSE(project_quad(persp, behind, OpaqueSampler(), 0.4f, q));
  EXPECT_TRUE(q.bounds.empty());
}

TEST(PatternStages, TileStagesReachOnlyTheQuadsRowsAndResolveTheLayers) {
  using namespace pattern_detail;
  const Camera cam = pixel_camera();
  const std::vector<Micropolygon> mps = {pixel_quad()};
  PatternParams s;
  s.tile_size = 16;
  s.base_gray = 0.25f;
  PatternScratch scratch;
  scratch.quads.resize(1);
  scratch.quads[0].mp = 0;
  ASSERT_TRUE(project_quad(cam, mps[0], OpaqueSampler(), 0.4f, scratch.quads[0]));
  scratch.grid.reset(16, 16, 16);
  scratch.grid.bin(1, [&](size_t) { return scratch.quads[0].bounds; });
  scratch.clipped_grid.reset(16, 16, 16);
  scratch.clipped_grid.bin(0, [&](size_t) { return PixelRect{}; });
  Image prepass(16, 16, 1, std::numeric_limits<float>::infinity());
  for (int y = 0; y < 16; ++y) prepass.at(0, y, 0) = 0.5f;  // the body: column 0
  Image out(16, 16, 2);
  const PatternTileContext ctx{cam, mps, scratch.quads, scratch, nullptr, &prepass, s, nullptr, out};
  std::vector<uint64_t> keys(16 * 16 * 3 + kKeySlack);
  std::vector<float> col(16 * 16 * 3 + kKeySlack);
  std::vector<uint32_t> order;
  PatternTile<3, false, OpaqueSampler> tile(ctx, OpaqueSampler(), 0, 3, keys.data(), col.data(), order);
  tile.find_reach();
  for (int y = 0; y < 16; ++y) EXPECT_EQ(tile.covered(y), y >= 6 && y < 9) << y;
  // A row no quad reaches takes the prepass alone: the body's base gray, coverage 1, or nothing.
  tile.prepass_only(0, 0, 16);
  EXPECT_EQ(out.at(0, 0, 0), 0.25f);
  EXPECT_EQ(out.at(0, 0, 1), 1.0f);
  EXPECT_EQ(out.at(5, 0, 1), 0.0f);
  // Layers from the prepass, the quad drawn into all three, then resolved.
  tile.init_layers();
  tile.traverse<true>(0, 3);
  tile.resolve();
  for (int y = 6; y < 9; ++y)
    for (int x = 0; x < 16; ++x) {
      const bool quad = x >= 4 && x < 8;
      EXPECT_EQ(out.at(x, y, 0), quad ? 0.5f : x == 0 ? 0.25f : 0.0f) << x << "," << y;
      EXPECT_EQ(out.at(x, y, 1), quad || x == 0 ? 1.0f : 0.0f) << x << "," << y;
    }
}

}  // namespace pelt

namespace pelt {
namespace {
struct ViewByIndex : ViewSelector {
  uint16_t view = 0;
  ImageChoice select(const Vec3&, const Vec3&, const Vec3&) const override {
    ImageChoice c;
    c.image[0] = view;
    return c;
  }
};
}  // namespace

// A point a little behind the silhouette carries strands that reach past it: kept within the
// cull margin, dropped beyond it or with no margin.
TEST(Micropolygon, CullingKeepsPointsWithinTheMarginBehindTheSilhouette) {
  const Camera cam = test_camera(64, 64, Vec3(0, 0, 3));
  const Vec3 p(0, 0, 0);
  const Vec3 v = cam.view_vector(p);
  auto kept = [&](float behind_deg, float margin_deg) {
    // A normal `behind_deg` past perpendicular to the view, away from the eye.
    Vec3 side, up;
    orthonormal_basis(v, side, up);
    const float b = radians(behind_deg);
    const Vec3 n = glm::normalize(std::cos(b) * side - std::sin(b) * v);
    const Vec3 t = glm::normalize(n + side);
    MicropolygonParams prm;
    prm.cull_min_cos = -std::sin(radians(margin_deg));
    std::vector<Micropolygon> out;
    build_micropolygons(&p, &n, &t, 1, cam, prm, ViewByIndex(), out);
    return out.size();
  };
  EXPECT_EQ(kept(10, 30), 1u);
  EXPECT_EQ(kept(25, 30), 1u);
  EXPECT_EQ(kept(40, 30), 0u);
  EXPECT_EQ(kept(10, 0), 0u);
  EXPECT_EQ(kept(-10, 0), 1u);  // in front of the silhouette: always drawn
}

// The base anchor puts the root of the view drawn on the point: each view frames its tuft with
// its own root.
TEST(Micropolygon, BaseAnchorUsesTheDrawnViewsRoot) {
  const Camera cam = test_camera(64, 64, Vec3(0, 0, 3));
  const Vec3 p(0.1f, 0.2f, 0), n(0, 0, 1), t = glm::normalize(Vec3(0, 1, 0.5f));
  MicropolygonParams prm;
  prm.anchor = Anchor::Base;
  prm.view_root_v = {0.05f, 0.4f};
  for (uint16_t view : {0, 1}) {
    ViewByIndex sel;
    sel.view = view;
    std::vector<Micropolygon> out;
    build_micropolygons(&p, &n, &t, 1, cam, prm, sel, out);
    ASSERT_EQ(out.size(), 1u);
    const Micropolygon& m = out[0];
    // The point sits at (u, v) = (0.5, root) of the quad.
    const Vec3 pv = m.corner[3] - m.corner[0], ph = m.corner[1] - m.corner[0];
    const Vec3 at = m.corner[0] + 0.5f * ph + prm.view_root_v[view] * pv;
    EXPECT_NEAR(glm::length(at - p), 0.0f, 1e-5f) << "view " << view;
  }
  prm.anchor = Anchor::Center;
  std::vector<Micropolygon> out;
  build_micropolygons(&p, &n, &t, 1, cam, prm, ViewByIndex(), out);
  const Vec3 centre = 0.25f * (out[0].corner[0] + out[0].corner[1] + out[0].corner[2] + out[0].corner[3]);
  EXPECT_NEAR(glm::length(centre - p), 0.0f, 1e-5f);
}

}  // namespace pelt

namespace pelt {
namespace {
// Every texel of alpha `alpha` and gray 0.5.
struct FlatSampler {
  float alpha = 0.25f;
  struct Fetcher {
    float alpha;
    void operator()(float, float, float, float& ga, float& a) const { a = alpha, ga = 0.5f * alpha; }
  };
  Fetcher prepare(const Micropolygon&) const { return {alpha}; }
};

double mean_coverage(const Image& img) {
  double c = 0;
  for (size_t i = 0; i < img.pixel_count(); ++i) c += img.data()[i * 2 + 1];
  return c / double(img.pixel_count());
}
}  // namespace

// pattern.threshold_jitter: the offset is a fixed function of the point, spread over
// (-jitter, 0]; alpha below the lowest threshold, never drawn by the paper's test, is drawn by
// some micropolygons (fractional coverage in expectation), what the paper draws by every one.
TEST(Pattern, ThresholdJitterGivesFractionalCoverageAndKeepsOpaqueTexels) {
  double sum = 0, lo = 1, hi = -1;
  for (uint32_t id = 0; id < 20000; ++id) {
    const float d = threshold_offset(id, 0.3f);
    ASSERT_EQ(d, threshold_offset(id, 0.3f));
    ASSERT_GT(d, -0.3f);
    ASSERT_LE(d, 0.0f);
    sum += d, lo = std::min<double>(lo, d), hi = std::max<double>(hi, d);
  }
  EXPECT_NEAR(sum / 20000, -0.15, 0.01);
  EXPECT_LT(lo, -0.29);
  EXPECT_GT(hi, -0.01);

  const Camera cam = test_camera(96, 96);
  const auto mps = random_mps(cam, 400, 3);
  PatternParams s;
  auto draw = [&](float alpha, float jitter) {
    s.threshold_jitter = jitter;
    PatternScratch scratch;
    Image out;
    pattern_pass(cam, mps, FlatSampler{alpha}, nullptr, nullptr, s, scratch, out);
    return out;
  };
  EXPECT_EQ(mean_coverage(draw(0.25f, 0.0f)), 0.0);  // below every threshold
  const Image faint = draw(0.25f, 0.3f);
  const Image opaque = draw(1.0f, 0.0f), opaque_j = draw(1.0f, 0.3f);
  const double drawn = mean_coverage(opaque);
  EXPECT_GT(mean_coverage(faint), 0.05 * drawn);
  EXPECT_LT(mean_coverage(faint), 0.6 * drawn);
  EXPECT_EQ(opaque.data(), opaque_j.data());  // alpha 1 passes every shifted threshold
  // Downward only: a texel the paper draws at a layer is drawn there with the jitter too.
  const Image mid = draw(0.45f, 0.0f), mid_j = draw(0.45f, 0.3f);
  EXPECT_GE(mean_coverage(mid_j), mean_coverage(mid));
}

}  // namespace pelt
