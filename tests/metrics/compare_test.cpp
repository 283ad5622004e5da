// The fidelity metrics on small synthetic pictures built here: identical images score perfectly,
// and each kind of damage (shift, blur, darkening, streaks, a black ring, no fuzz past the
// outline) moves the metric meant to catch it, the right way.
#include <pelt/core/error.h>
#include <pelt/core/rng.h>
#include <pelt/metrics/compare.h>
#include <pelt/metrics/plane.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pelt::metrics {
namespace {

constexpr int kSize = 96;

// Fine random texture (white noise, 3x3 box) times a smooth left-to-right shading.
Plane texture(uint64_t seed, int size = kSize) {
  Rng rng(seed);
  Plane n(size, size);
  for (float& v : n.v) v = rng.uniform();
  const Plane t = box_filter(n, 1);
  Plane out(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      out.at(x, y) = (0.25f + 0.3f * float(x) / float(size)) * (1.0f + 2.4f * (t.at(x, y) - 0.5f));
  return out;
}

// An RGBA picture: a disc of `radius` around the centre (shifted by dx) covered with `lum`.
Image disc(const Plane& lum, float radius, int dx = 0) {
  const int s = lum.width;
  Image im(s, s, 4, 0.0f);
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      const float cx = float(x - dx) + 0.5f - 0.5f * s, cy = float(y) + 0.5f - 0.5f * s;
      const int sx = std::clamp(x - dx, 0, s - 1);
      const float l = lum.at(sx, y);
      float* p = im.pixel(x, y);
      p[0] = p[1] = p[2] = l;
      p[3] = cx * cx + cy * cy <= radius * radius ? 1.0f : 0.0f;
    }
  return im;
}

NamedImage named(Image im, const char* name) {
  return NamedImage{std::move(im), name};
}

CompareResult cmp(const Image& a, const Image& b, const CompareOptions& o = {}, const Image* body = nullptr) {
  const NamedImage na = named(a, "a.png"), nb = named(b, "b.png");
  if (!body) return compare_images(na, nb, nullptr, o);
  const NamedImage nbody = named(*body, "body.png");
  return compare_images(na, nb, &nbody, o);
}

TEST(Compare, IdenticalImagesScorePerfectly) {
  const Image a = disc(texture(1), 36);
  const CompareResult r = cmp(a, a);
  EXPECT_EQ(r.a.key, "alpha");
  EXPECT_DOUBLE_EQ(r.coverage_iou, 1.0);
  EXPECT_DOUBLE_EQ(r.band_iou, 1.0);
  EXPECT_GT(r.band_px, 0u);
  EXPECT_NEAR(r.ssim, 1.0, 1e-6);
  EXPECT_NEAR(r.ssim_lowpass, 1.0, 1e-6);
  EXPECT_NEAR(r.ssim_coarse, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.mean_luminance_ratio, 1.0);
  EXPECT_DOUBLE_EQ(r.strand_contrast_ratio, 1.0);
  EXPECT_DOUBLE_EQ(r.coherence_diff, 0.0);
  EXPECT_DOUBLE_EQ(r.local_coherence_diff, 0.0);
  EXPECT_DOUBLE_EQ(r.orientation_diff_deg, 0.0);
  EXPECT_DOUBLE_EQ(r.luminance_w1, 0.0);
  EXPECT_EQ(r.dark_outliers_px, 0u);
  EXPECT_EQ(r.a.black_px, 0u);
  EXPECT_GT(r.a.strand_contrast, 0.05);
  // The quantiles are ordered and inside the texture's range.
  for (size_t k = 1; k < r.a.quantiles.size(); ++k) EXPECT_LE(r.a.quantiles[k - 1], r.a.quantiles[k]);
  EXPECT_GT(r.a.quantiles[0], 0.0);
  EXPECT_EQ(r.a.covered_px, r.b.covered_px);
}

TEST(Compare, ShiftLowersCoverageAndFineSsimMoreThanLowPass) {
  const Plane t = texture(2);
  const Image ref = disc(t, 36);
  const CompareResult r1 = cmp(disc(t, 36, 1), ref), r4 = cmp(disc(t, 36, 4), ref);
  EXPECT_LT(r1.coverage_iou, 1.0);
  EXPECT_LT(r4.coverage_iou, r1.coverage_iou);
  EXPECT_LT(r4.band_iou, r1.band_iou);
  EXPECT_LT(r4.band_iou, r4.coverage_iou);     // the band is where a shift shows
  EXPECT_LT(r1.ssim, 0.9);                     // strands one pixel off: fine structure lost
  EXPECT_GT(r1.ssim_lowpass, r1.ssim + 0.05);  // the shading is still where it was
  EXPECT_GT(r4.ssim_coarse, r4.ssim);
  // A shifted texture is the same texture: the distribution and structure stay close.
  EXPECT_NEAR(r4.mean_luminance_ratio, 1.0, 0.05);
  EXPECT_NEAR(r4.strand_contrast_ratio, 1.0, 0.1);
}

TEST(Compare, BlurLowersStrandContrastButKeepsTheShading) {
  const Plane t = texture(3);
  const Image ref = disc(t, 36);
  const CompareResult r = cmp(disc(box_filter(t, 2), 36), ref);
  EXPECT_LT(r.strand_contrast_ratio, 0.6);
  EXPECT_NEAR(r.mean_luminance_ratio, 1.0, 0.02);
  EXPECT_DOUBLE_EQ(r.coverage_iou, 1.0);
  EXPECT_LT(r.ssim, 0.8);
  EXPECT_GT(r.ssim_lowpass, 0.9);   // blurred below the fur scale: the low-pass picture is the same
  EXPECT_GT(r.luminance_w1, 0.05);  // a narrower distribution
  EXPECT_GT(r.a.quantiles[0], r.b.quantiles[0]);
  EXPECT_LT(r.a.quantiles[6], r.b.quantiles[6]);
}

TEST(Compare, DarkeningHalvesTheMeanAndKeepsTheRelativeContrast) {
  const Plane t = texture(4);
  Plane dark = t;
  for (float& v : dark.v) v *= 0.5f;
  const CompareResult r = cmp(disc(dark, 36), disc(t, 36));
  EXPECT_NEAR(r.mean_luminance_ratio, 0.5, 1e-4);
  EXPECT_NEAR(r.strand_contrast_ratio, 1.0, 1e-4);
  EXPECT_NEAR(r.a.quantiles[3], 0.5 * r.b.quantiles[3], 1e-5);
  EXPECT_NEAR(r.luminance_w1, 0.5, 1e-3);
  EXPECT_LT(r.ssim, 0.99);
  EXPECT_LT(r.ssim_lowpass, 0.99);
  EXPECT_NEAR(r.coherence_diff, 0.0, 1e-6);  // orientation statistics do not depend on scale
}

// Stripes of period 8 px with a little noise, along `angle_deg` (0 = horizontal stripes).
Plane stripes(float angle_deg, uint64_t seed) {
  Rng rng(seed);
  Plane p(kSize, kSize);
  const float a = radians(angle_deg);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      // Distance across the stripes, with y up.
      const float across = -std::sin(a) * float(x) + std::cos(a) * float(-y);
      p.at(x, y) = 0.4f + 0.25f * std::sin(2.0f * kPi * across / 8.0f) + 0.02f * rng.uniform();
    }
  return p;
}

// The angle between two orientations (degrees, modulo 180).
double angle_apart(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

TEST(Compare, StreaksAreCoherentAndCrossingStrandsAreNot) {
  const Image noise = disc(texture(5), 40);
  for (float angle : {0.0f, 45.0f, 90.0f, 135.0f}) {
    const CompareResult r = cmp(disc(stripes(angle, 6), 40), noise);
    EXPECT_GT(r.a.gradients.coherence, 0.9) << angle;
    EXPECT_GT(r.a.gradients.local_coherence, 0.9) << angle;
    EXPECT_LT(angle_apart(r.a.gradients.orientation_deg, angle), 1.0) << angle;
    EXPECT_GE(r.a.gradients.orientation_deg, 0.0);
    EXPECT_LT(r.a.gradients.orientation_deg, 180.0);
    EXPECT_LT(r.b.gradients.coherence, 0.15);
    EXPECT_LT(r.b.gradients.local_coherence, 0.4);
    EXPECT_GT(r.coherence_diff, 0.75);
    EXPECT_GT(r.local_coherence_diff, 0.5);
  }
  const CompareResult hv = cmp(disc(stripes(0, 7), 40), disc(stripes(90, 8), 40));
  EXPECT_NEAR(hv.orientation_diff_deg, 90.0, 2.0);
  const CompareResult close = cmp(disc(stripes(170, 7), 40), disc(stripes(5, 8), 40));
  EXPECT_NEAR(close.orientation_diff_deg, 15.0, 1.5);  // angles wrap at 180
}

// A path-traced reference at a few samples holds noise that is no strand structure: the twin (the
// same picture with other noise) takes it out of the reference's strand contrast and gradient
// statistics, which then match the clean picture's; the render's own statistics do not change.
TEST(Compare, TwinTakesTheReferencesNoiseOutOfItsStructure) {
  const Plane clean = stripes(30, 21);
  auto noisy = [&](uint64_t seed) {
    Rng rng(seed);
    Plane p = clean;
    for (float& v : p.v) v *= 1.0f + 0.9f * (rng.uniform() - 0.5f);  // pixel noise, 26 % RMS
    return disc(p, 40);
  };
  const Image a = disc(clean, 40), b = noisy(31), twin = noisy(32);
  const CompareResult truth = cmp(a, a);
  const CompareResult raw = cmp(a, b);
  const NamedImage na = named(a, "a.png"), nb = named(b, "b.png"), nt = named(twin, "twin.png");
  const CompareResult r = compare_images(na, nb, nullptr, {}, &nt);
  // Without the twin the noise adds to the contrast and blurs the stripes' one direction.
  EXPECT_GT(raw.b.strand_contrast, 1.15 * truth.b.strand_contrast);
  EXPECT_LT(raw.b.gradients.local_coherence, truth.b.gradients.local_coherence - 0.2);
  EXPECT_TRUE(std::isnan(raw.b.noise_fraction));
  EXPECT_EQ(raw.b.strand_contrast_raw, raw.b.strand_contrast);
  // With it, what is left is the clean picture's.
  EXPECT_NEAR(r.b.strand_contrast, truth.b.strand_contrast, 0.04 * truth.b.strand_contrast);
  EXPECT_NEAR(r.strand_contrast_ratio, 1.0, 0.04);
  EXPECT_NEAR(r.b.gradients.local_coherence, truth.b.gradients.local_coherence, 0.05);
  EXPECT_NEAR(r.b.gradients.coherence, truth.b.gradients.coherence, 0.05);
  EXPECT_LT(angle_apart(r.b.gradients.orientation_deg, 30.0), 2.0);
  EXPECT_EQ(r.b.strand_contrast_raw, raw.b.strand_contrast);
  const double share = 1.0 - std::pow(truth.b.strand_contrast / raw.b.strand_contrast, 2.0);
  EXPECT_NEAR(r.b.noise_fraction, share, 0.05);
  EXPECT_EQ(r.a.strand_contrast, raw.a.strand_contrast);  // A is not touched
  EXPECT_EQ(r.ssim, raw.ssim);
  // The reference as its own twin has no noise: the same numbers as without one.
  const CompareResult self = compare_images(na, nb, nullptr, {}, &nb);
  EXPECT_EQ(self.b.noise_fraction, 0.0);
  EXPECT_EQ(self.b.strand_contrast, raw.b.strand_contrast);
  EXPECT_NEAR(self.b.gradients.local_coherence, raw.b.gradients.local_coherence, 1e-9);
  // A twin of another size is named.
  const NamedImage small = named(disc(texture(12, 64), 20), "small.png");
  try {
    compare_images(na, nb, nullptr, {}, &small);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "small.png");
  }
}

// Fur-like structure: white noise smeared along x over 5 pixels (short streaks, local coherence
// about a half, as the references' fur), on a larger picture so the windows' statistics settle.
Plane streaks(uint64_t seed, int size) {
  Rng rng(seed);
  Plane n(size, size), out(size, size);
  for (float& v : n.v) v = rng.uniform();
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float sum = 0;
      for (int k = -2; k <= 2; ++k) sum += n.at(std::clamp(x + k, 0, size - 1), y);
      out.at(x, y) = 0.2f * (1.0f + 1.6f * (sum / 5 - 0.5f));
    }
  return out;
}

// Path-tracing noise blurs a window's structure tensor in every direction; the twin must take it
// out of the local coherence without inventing coherence (subtracting a noise tensor estimated
// from the difference of the two renders did: the noise's fluctuations in each window read as
// anisotropy, +0.07 on fur at a 70 % noise share) and, at a noise share like the 128-sample
// references' (about 30 %), come within 0.02 of the clean picture's. At the 32-sample share
// (70 %) the per-window estimate still falls about 0.1 short (a square root of a noisy square is
// low on average), which is why the references have 128 samples (docs/references.md).
TEST(Compare, TwinLocalCoherenceIsNotInflatedByTheNoise) {
  constexpr int kBig = 256;
  const Plane clean = streaks(5, kBig);
  auto noisy = [&](uint64_t seed, float rms) {
    Rng rng(seed);
    Plane p = clean;
    for (float& v : p.v) v *= std::max(0.0f, 1.0f + rms * std::sqrt(12.0f) * (rng.uniform() - 0.5f));
    return disc(p, 120);
  };
  const Image a = disc(clean, 120);
  const double truth = cmp(a, a).b.gradients.local_coherence;
  ASSERT_GT(truth, 0.3);
  ASSERT_LT(truth, 0.8);
  const NamedImage na = named(a, "a.png");
  for (const float rms : {0.13f, 0.3f}) {
    const NamedImage nb = named(noisy(11, rms), "b.png"), nt = named(noisy(12, rms), "twin.png");
    const CompareResult r = compare_images(na, nb, nullptr, {}, &nt);
    const double share = r.b.noise_fraction, est = r.b.gradients.local_coherence;
    SCOPED_TRACE(::testing::Message()
                 << "noise share " << share << ", truth " << truth << ", estimate " << est);
    EXPECT_LE(est, truth + 0.01);
    if (share < 0.5) {
      EXPECT_NEAR(est, truth, 0.02);
    }
    EXPECT_NEAR(r.b.strand_contrast, r.a.strand_contrast, 0.03 * r.a.strand_contrast);
  }
}

TEST(Compare, BlackRingInsideCoverageIsCountedAndFlagged) {
  const Plane t = texture(9);
  const Image ref = disc(t, 40);
  Image a = ref;
  size_t ring = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const float cx = float(x) + 0.5f - 0.5f * kSize, cy = float(y) + 0.5f - 0.5f * kSize;
      const float d = std::sqrt(cx * cx + cy * cy);
      if (d >= 30 && d < 33) {
        float* p = a.pixel(x, y);
        p[0] = p[1] = p[2] = 0.0f;
        ++ring;
      }
    }
  ASSERT_GT(ring, 400u);
  CompareOptions exact;
  exact.dark_radius_px = 0;
  const CompareResult r = cmp(a, ref, exact);
  // Every ring pixel but those where the reference itself is that dark.
  size_t expected = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const float* pa = a.pixel(x, y);
      const float* pr = ref.pixel(x, y);
      if (pa[0] == 0 && pr[0] > 0 && gray_from_rgb(pr[0], pr[1], pr[2]) >= float(r.dark_threshold))
        ++expected;
    }
  EXPECT_GT(expected, ring * 9 / 10);
  EXPECT_EQ(r.a.black_px, ring);
  EXPECT_NEAR(r.a.black_fraction, double(ring) / double(r.a.covered_px), 1e-12);
  EXPECT_EQ(r.b.black_px, 0u);
  EXPECT_EQ(r.dark_outliers_px, expected);
  EXPECT_GT(r.dark_threshold, 0.0);
  EXPECT_NEAR(r.dark_outliers_fraction, double(expected) / double(r.a.covered_px), 1e-12);
  EXPECT_LT(r.mean_luminance_ratio, 1.0);
  EXPECT_LT(r.a.quantiles[0], r.b.quantiles[0]);

  // With the default radius, ring pixels next to the reference's own darkest pixels are excused.
  const CompareResult near = cmp(a, ref);
  EXPECT_LE(near.dark_outliers_px, expected);
  EXPECT_GE(near.dark_outliers_px, ring * 8 / 10);
  // Where the reference is dark too, darkness is not an outlier.
  const CompareResult same = cmp(a, a);
  EXPECT_EQ(same.dark_outliers_px, 0u);
  EXPECT_EQ(same.b.black_px, ring);
  // A higher black threshold counts more, zero counts none.
  CompareOptions o;
  o.black_threshold = 0.0f;
  EXPECT_EQ(cmp(a, ref, o).a.black_px, 0u);
}

TEST(Compare, BandIouSeesFurThatDoesNotStandPastTheBody) {
  const Plane t = texture(10);
  const Image body = disc(Plane(kSize, kSize, 0.5f), 30);
  const Image ref = disc(t, 34);  // the reference's fur reaches 4 px past the body
  const CompareResult flat = cmp(disc(t, 30), ref, {}, &body);
  const CompareResult fuzzy = cmp(disc(t, 34), ref, {}, &body);
  EXPECT_TRUE(flat.band_from_body);
  EXPECT_EQ(flat.body_key, "alpha");
  EXPECT_DOUBLE_EQ(fuzzy.band_iou, 1.0);
  EXPECT_LT(flat.band_iou, 0.75);
  EXPECT_LT(flat.band_iou, flat.coverage_iou);  // the band isolates the outline
  EXPECT_DOUBLE_EQ(flat.beyond_body_a, 0.0);
  EXPECT_GT(flat.beyond_body_b, 2 * kPi * 30 * 3);
  EXPECT_DOUBLE_EQ(fuzzy.beyond_body_a, fuzzy.beyond_body_b);
  // The band: every pixel within band_px of the body's outline (an annulus about 2 x 6 px wide).
  EXPECT_NEAR(double(flat.band_px), 2 * kPi * 30 * 13, 2 * kPi * 30 * 2);
  CompareOptions narrow;
  narrow.band_px = 2;
  EXPECT_LT(cmp(disc(t, 30), ref, narrow, &body).band_px, flat.band_px);
  // Without a body the band follows the reference's outline.
  const CompareResult no_body = cmp(disc(t, 30), ref);
  EXPECT_FALSE(no_body.band_from_body);
  EXPECT_LT(no_body.band_iou, 0.75);
}

TEST(Compare, CoverageFromAlphaBackdropOrNothing) {
  Plane t = texture(11);
  for (float& v : t.v) v *= 0.8f;  // no fur pixel as light as the backdrop
  const Image rgba = disc(t, 30);
  // The same picture over a white backdrop, without alpha: keyed from the border.
  Image rgb(kSize, kSize, 3);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = rgba.at(x, y, 3) > 0 ? rgba.at(x, y, c) : 1.0f;
  std::string used;
  const Image keyed = coverage_of(rgb, CoverageKey{}, &used);
  EXPECT_EQ(used, "key #ffffff");
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) ASSERT_EQ(keyed.at(x, y, 0), rgba.at(x, y, 3)) << x << "," << y;
  const CompareResult r = cmp(rgb, rgba);
  EXPECT_EQ(r.a.key, "key #ffffff");
  EXPECT_EQ(r.b.key, "alpha");
  EXPECT_DOUBLE_EQ(r.coverage_iou, 1.0);
  EXPECT_NEAR(r.ssim, 1.0, 1e-6);
  // An explicit key colour; none; alpha without alpha is none; texture to the border is none.
  coverage_of(rgb, parse_coverage_key("#FFFFFF"), &used);
  EXPECT_EQ(used, "key #ffffff");
  coverage_of(rgb, parse_coverage_key("#000000"), &used);
  EXPECT_EQ(used, "key #000000");
  coverage_of(rgba, parse_coverage_key("none"), &used);
  EXPECT_EQ(used, "none");
  coverage_of(rgb, parse_coverage_key("alpha"), &used);
  EXPECT_EQ(used, "none");
  Image full = rgba;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) full.at(x, y, 3) = 1.0f;
  const Image c = coverage_of(full, CoverageKey{}, &used);
  EXPECT_EQ(used, "none");
  EXPECT_EQ(c.at(0, 0, 0), 1.0f);
  // Gray + alpha and gray images work too.
  EXPECT_NEAR(cmp(rgba.converted(2), rgba).ssim, 1.0, 1e-5);
  EXPECT_THROW(parse_coverage_key("#12345"), UsageError);
  EXPECT_THROW(parse_coverage_key("green"), UsageError);
}

TEST(Compare, BadInputsNameTheirFile) {
  const Image a = disc(texture(12), 30);
  const Image small = disc(texture(12, 64), 20);
  try {
    cmp(a, small);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "b.png");
    EXPECT_NE(std::string(e.what()).find("is 64 x 64 pixels but a.png is 96 x 96"), std::string::npos)
        << e.what();
  }
  try {
    cmp(a, a, {}, &small);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "body.png");
  }
  Image nan = a;
  nan.at(5, 7, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    cmp(a, nan);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "b.png: pixel (5, 7) holds a value that is not a finite number");
  }
  CompareOptions bad;
  bad.scale_px = 0;
  EXPECT_THROW(cmp(a, a, bad), UsageError);
}

TEST(Compare, NothingCoveredIsUndefinedNotACrash) {
  const Image empty(16, 16, 4, 0.0f);
  const CompareResult r = cmp(empty, empty);
  EXPECT_TRUE(std::isnan(r.coverage_iou));
  EXPECT_TRUE(std::isnan(r.band_iou));
  EXPECT_TRUE(std::isnan(r.mean_luminance_ratio));
  EXPECT_TRUE(std::isnan(r.a.gradients.coherence));
  EXPECT_TRUE(std::isnan(r.dark_outliers_fraction));
  EXPECT_NEAR(r.ssim, 1.0, 1e-6);  // over the whole (black) image
  // A tiny image at a coarse scale larger than itself still works.
  CompareOptions o;
  o.coarse_px = 64;
  const Image a = disc(texture(13, 16), 6);
  EXPECT_NEAR(cmp(a, a, o).ssim_coarse, 1.0, 1e-6);
}

TEST(Compare, DifferenceImageIsBlackWhereEqualAndColouredWhereNot) {
  const Plane t = texture(14);
  const Image ref = disc(t, 30);
  Plane bright = t;
  for (float& v : bright.v) v *= 1.5f;
  const NamedImage nb = named(ref, "b.png");
  const Image same = difference_image(nb, nb, {});
  ASSERT_EQ(same.channels(), 3);
  for (float v : same.data()) ASSERT_EQ(v, 0.0f);
  const Image d = difference_image(named(disc(bright, 30), "a.png"), nb, {});
  const float* centre = d.pixel(kSize / 2, kSize / 2);
  EXPECT_GT(centre[0], centre[2]);  // A brighter: orange
  const float* outside = d.pixel(1, 1);
  EXPECT_EQ(outside[0] + outside[1] + outside[2], 0.0f);
  const Image d2 = difference_image(nb, named(disc(bright, 30), "a.png"), {});
  EXPECT_LT(d2.pixel(kSize / 2, kSize / 2)[0], d2.pixel(kSize / 2, kSize / 2)[2]);  // darker: blue
}

// The building blocks against brute force.
TEST(Plane, DistanceTransformIsExact) {
  Rng rng(20);
  Plane seed(23, 17);
  for (float& v : seed.v) v = rng.uniform() < 0.03f ? 1.0f : 0.0f;
  seed.at(3, 4) = 1;
  const Plane d = distance_to(seed);
  for (int y = 0; y < seed.height; ++y)
    for (int x = 0; x < seed.width; ++x) {
      float best = std::numeric_limits<float>::infinity();
      for (int sy = 0; sy < seed.height; ++sy)
        for (int sx = 0; sx < seed.width; ++sx)
          if (seed.at(sx, sy) != 0) best = std::min(best, std::hypot(float(x - sx), float(y - sy)));
      ASSERT_NEAR(d.at(x, y), best, 1e-4f) << x << "," << y;
    }
  EXPECT_TRUE(std::isinf(distance_to(Plane(5, 5)).at(2, 2)));
}

TEST(Plane, BoxMaxDownsampleAndSsim) {
  Rng rng(21);
  Plane p(13, 9);
  for (float& v : p.v) v = rng.uniform();
  const Plane b = box_filter(p, 2), m = max_filter(p, 1);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      double s = 0, n = 0;
      float mx = 0;
      for (int v = std::max(0, y - 2); v <= std::min(p.height - 1, y + 2); ++v)
        for (int u = std::max(0, x - 2); u <= std::min(p.width - 1, x + 2); ++u) s += p.at(u, v), ++n;
      for (int v = std::max(0, y - 1); v <= std::min(p.height - 1, y + 1); ++v)
        for (int u = std::max(0, x - 1); u <= std::min(p.width - 1, x + 1); ++u)
          mx = std::max(mx, p.at(u, v));
      ASSERT_NEAR(b.at(x, y), s / n, 1e-5);
      ASSERT_EQ(m.at(x, y), mx);
    }
  const Plane d = downsample(p, 4);
  ASSERT_EQ(d.width, 4);
  ASSERT_EQ(d.height, 3);
  EXPECT_NEAR(d.at(3, 2), p.at(12, 8), 1e-6);  // the last block holds one pixel
  double s = 0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) s += p.at(x, y);
  EXPECT_NEAR(d.at(0, 0), s / 16, 1e-6);
  // SSIM: 1 for identical, lower for noise added, bounded by 1.
  Plane q = p;
  for (float& v : q.v) v = std::clamp(v + 0.5f * (rng.uniform() - 0.5f), 0.0f, 1.0f);
  const Plane same = ssim_map(p, p), diff = ssim_map(p, q);
  double mean = 0;
  for (size_t i = 0; i < diff.size(); ++i) {
    EXPECT_NEAR(same.v[i], 1.0f, 1e-5f);
    EXPECT_LE(diff.v[i], 1.0f + 1e-6f);
    mean += diff.v[i];
  }
  EXPECT_LT(mean / double(diff.size()), 0.95);
  // The outline of a square: its inner and outer rings.
  Plane sq(8, 8);
  for (int y = 2; y < 6; ++y)
    for (int x = 2; x < 6; ++x) sq.at(x, y) = 1;
  const Plane o = outline(sq);
  EXPECT_EQ(o.at(2, 3), 1.0f);
  EXPECT_EQ(o.at(1, 3), 1.0f);
  EXPECT_EQ(o.at(3, 3), 0.0f);
  EXPECT_EQ(o.at(0, 3), 0.0f);
  EXPECT_EQ(o.at(1, 1), 0.0f);  // diagonal only: not an outline
}

}  // namespace
}  // namespace pelt::metrics
