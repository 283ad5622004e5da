// Prefiltering (§4.4 needs it so small micropolygons do not shimmer): mip pyramids with
// alpha-weighted averaging, bilinear and trilinear sampling, texture-coordinate conventions.
#include <pelt/core/math.h>
#include <pelt/core/rng.h>
#include <pelt/material/image_ops.h>
#include <pelt/material/unit_texture.h>
#include <pelt/render/micropolygons.h>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

namespace pelt {

namespace {

Image random_gray_alpha(int w, int h, uint64_t seed) {
  Rng rng(seed);
  Image img(w, h, 2);
  for (float& v : img.data()) v = rng.uniform();
  return img;
}

// Σ gray·alpha and Σ alpha over a level, per texel area (so levels compare).
void level_means(const UnitTexture& t, int view, int k, double& premul, double& alpha) {
  const UnitTexture::Level& L = t.level(view, k);
  premul = alpha = 0.0;
  for (int i = 0; i < L.width * L.height; ++i) {
    premul += t.texels()[L.offset + 2 * size_t(i)];
    alpha += t.texels()[L.offset + 2 * size_t(i) + 1];
  }
  premul /= double(L.width) * L.height;
  alpha /= double(L.width) * L.height;
}

}  // namespace

TEST(UnitTexture, LevelSizesHalveDownToOne) {
  const Image img(5, 3, 2, 0.5f);
  const UnitTexture t({&img});
  ASSERT_EQ(t.view_count(), 1);
  ASSERT_EQ(t.level_count(0), 3);
  EXPECT_EQ(t.level(0, 0).width, 5);
  EXPECT_EQ(t.level(0, 0).height, 3);
  EXPECT_EQ(t.level(0, 1).width, 2);
  EXPECT_EQ(t.level(0, 1).height, 1);
  EXPECT_EQ(t.level(0, 2).width, 1);
  EXPECT_EQ(t.level(0, 2).height, 1);
  // Gray and alpha per texel, again with a one-texel border, and one alpha bound per
  // (w + 1) x (h + 1) bilinear lookup corner.
  EXPECT_EQ(t.memory_bytes(),
            ((15 + 2 + 1) * 2 + (7 * 5 + 4 * 3 + 3 * 3) * 2 + (6 * 4 + 3 * 2 + 2 * 2)) * sizeof(float));
}

TEST(UnitTexture, MipsKeepTheAlphaWeightedMean) {
  // Odd sizes on purpose: the area average keeps the mean exactly even when halving rounds down.
  const Image a = random_gray_alpha(37, 23, 1), b = random_gray_alpha(64, 16, 2);
  const UnitTexture t({&a, &b}, /*preserve_coverage=*/false);
  for (int v = 0; v < 2; ++v) {
    double p0, a0;
    level_means(t, v, 0, p0, a0);
    for (int k = 1; k < t.level_count(v); ++k) {
      double p, al;
      level_means(t, v, k, p, al);
      EXPECT_NEAR(p, p0, 2e-5) << "view " << v << " level " << k;
      EXPECT_NEAR(al, a0, 2e-5) << "view " << v << " level " << k;
    }
  }
}

TEST(UnitTexture, TransparentTexelsDoNotDarkenTheEdges) {
  // Left half: gray 1, opaque. Right half: black and fully transparent.
  Image img(8, 4, 2, 0.0f);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) img.at(x, y, 0) = 1.0f, img.at(x, y, 1) = 1.0f;
  const UnitTexture t({&img});
  const int last = t.level_count(0) - 1;
  const GrayAlpha s = t.sample(0, 0.5f, 0.5f, float(last));
  EXPECT_NEAR(s.alpha, 0.5f, 1e-6f);
  EXPECT_NEAR(s.gray, 1.0f, 1e-6f);  // straight gray stays 1: the transparent black adds nothing
  // Bilinear across the edge at level 0: half coverage, still gray 1.
  const GrayAlpha e = t.sample(0, 0.5f, 0.5f, 0.0f);
  EXPECT_NEAR(e.alpha, 0.5f, 1e-6f);
  EXPECT_NEAR(e.gray, 1.0f, 1e-6f);
}

TEST(UnitTexture, CoordinatesRunFromTheBottomLeft) {
  const Image img = random_gray_alpha(4, 3, 3);
  const UnitTexture t({&img});
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      // v counts from the bottom: texel row j from the bottom is image row 2 - j.
      const GrayAlpha s = t.sample(0, (float(i) + 0.5f) / 4.0f, (float(j) + 0.5f) / 3.0f, 0.0f);
      EXPECT_NEAR(s.alpha, img.at(i, 2 - j, 1), 1e-6f);
      EXPECT_NEAR(s.gray * s.alpha, img.at(i, 2 - j, 0) * img.at(i, 2 - j, 1), 1e-6f);
    }
  // Outside the image, and NaN: nothing.
  for (auto uv : {Vec2(-0.01f, 0.5f), Vec2(0.5f, 1.01f), Vec2(1.5f, 0.2f), Vec2(std::nanf(""), 0.5f)}) {
    const GrayAlpha s = t.sample(0, uv.x, uv.y, 0.0f);
    EXPECT_EQ(s.alpha, 0.0f);
    EXPECT_EQ(s.gray, 0.0f);
  }
  // On the edge: clamped to the edge texels.
  const GrayAlpha c = t.sample(0, 0.0f, 0.0f, 0.0f);
  EXPECT_NEAR(c.alpha, img.at(0, 2, 1), 1e-6f);
}

TEST(UnitTexture, BilinearAndTrilinear) {
  Image img(2, 1, 2, 1.0f);
  img.at(0, 0, 0) = 0.2f, img.at(1, 0, 0) = 0.6f;
  const UnitTexture t({&img});
  EXPECT_NEAR(t.sample(0, 0.5f, 0.5f, 0.0f).gray, 0.4f, 1e-6f);
  EXPECT_NEAR(t.sample(0, 0.375f, 0.5f, 0.0f).gray, 0.3f, 1e-6f);
  // Level 1 is the 1x1 mean 0.4; lod 0.5 between the levels at u = 0.25 (level 0: 0.2).
  EXPECT_NEAR(t.sample(0, 0.25f, 0.5f, 0.5f).gray, 0.3f, 1e-6f);
  EXPECT_NEAR(t.sample(0, 0.25f, 0.5f, 7.0f).gray, 0.4f, 1e-6f);   // clamped to the last level
  EXPECT_NEAR(t.sample(0, 0.25f, 0.5f, -3.0f).gray, 0.2f, 1e-6f);  // and to level 0
  EXPECT_NEAR(t.sample_level(0, 1, 0.25f, 0.5f).gray, 0.4f, 1e-6f);
}

TEST(UnitTexture, FetcherIsSampleWithTheLevelChosenOnce) {
  // The pattern pass's per-micropolygon fetcher must give sample()'s values bit for bit (gray
  // premultiplied), at every level of detail, inside and outside the image; with a cutoff it may
  // skip only lookups whose alpha is below it.
  const Image a = random_gray_alpha(29, 64, 3), b = random_gray_alpha(17, 9, 4);
  const UnitTexture t({&a, &b});
  Rng rng(9);
  for (int view = 0; view < 2; ++view) {
    for (float lod : {-1.0f, 0.0f, 0.3f, 1.0f, 1.75f, 4.5f, 30.0f, std::nanf("")}) {
      const UnitTexture::Fetcher f = t.fetcher(view, lod);
      for (int i = 0; i < 200; ++i) {
        const float u = rng.uniform() * 1.2f - 0.1f, v = rng.uniform() * 1.2f - 0.1f;
        const GrayAlpha s = t.sample(view, u, v, lod);
        float ga, al;
        f(u, v, ga, al);
        ASSERT_EQ(al, s.alpha) << view << " " << lod << " " << u << " " << v;
        ASSERT_EQ(al > 1e-6f ? ga / al : 0.0f, s.gray) << view << " " << lod << " " << u << " " << v;
        // With a cutoff: skipped (alpha 0) only where the alpha is below it, exact elsewhere.
        const float cutoff = rng.uniform();
        f(u, v, cutoff, ga, al);
        if (al == 0.0f && s.alpha != 0.0f) {
          ASSERT_LT(s.alpha, cutoff) << view << " " << lod << " " << u << " " << v;
        } else {
          ASSERT_EQ(al, s.alpha);
        }
        ASSERT_GE(f.alpha_bound(u, v) + 1e-6f, s.alpha);
      }
    }
  }
}

TEST(UnitTexture, ACutoffAtTheAlphaItselfNeverSkipsTheLookup) {
  // The alpha bounds (one level's, and the blend of two levels' bounds between levels) must
  // hold with the rounding of the lookup itself: a cutoff equal to the lookup's alpha, the
  // sharpest case, must still fetch it, scalar and four at a time. Alphas a few ulps apart (where
  // the bounds are nearly reached and only rounding separates them), next to 0, 1 and others;
  // fractional levels of detail; coordinates on and near texel centres.
  Image a(23, 40, 2);
  Rng rng(41);
  for (size_t i = 0; i < a.data().size(); i += 2) {
    const float r = rng.uniform();
    float al = r < 0.1f ? 0.0f : r < 0.2f ? 1.0f : r < 0.3f ? rng.uniform() : 0.6f;
    for (int k = int(rng.next_u32() % 7); k > 0 && al > 0.0f && al < 1.0f; --k)
      al = std::nextafter(al, rng.uniform() < 0.5f ? 0.0f : 1.0f);
    a.data()[i] = rng.uniform();
    a.data()[i + 1] = al;
  }
  const UnitTexture t({&a}, false);
  for (float lod : {0.0f, 0.1f, 0.5f, 0.999f, 1.37f, 2.5f, 3.9f}) {
    const UnitTexture::Fetcher f = t.fetcher(0, lod);
    for (int i = 0; i < 4000; ++i) {
      F4 u, v;
      for (int l = 0; l < 4; ++l) {
        u[l] = rng.uniform(), v[l] = rng.uniform();
        if (i % 3 == 0) u[l] = (std::floor(u[l] * 23.0f) + 0.5f) / 23.0f;  // a texel centre
        if (i % 5 == 0) v[l] = std::nextafter((std::floor(v[l] * 40.0f) + 0.5f) / 40.0f, 2.0f);
      }
      for (int l = 0; l < 4; ++l) {
        float ga, al, g1, a1;
        f(u[l], v[l], ga, al);
        if (!(al > 0.0f)) continue;
        f(u[l], v[l], al, g1, a1);
        ASSERT_EQ(a1, al) << lod << " " << u[l] << " " << v[l];
        float ga4[4], a4[4];
        f.fetch4(u, v, al, 1 << l, ga4, a4);
        ASSERT_EQ(a4[l], al) << lod << " " << u[l] << " " << v[l];
      }
    }
  }
}

TEST(UnitTexture, Fetch4IsTheFetchLaneByLane) {
  // The pattern pass fetches four pixels at a time: each lane must be the scalar fetch's value bit
  // for bit (coordinates inside and outside the image, NaN, exact edges), lanes not asked for 0.
  const Image a = random_gray_alpha(29, 64, 3), b = random_gray_alpha(1, 1, 4);
  const UnitTexture t({&a, &b});
  Rng rng(23);
  const float special[] = {0.0f, 1.0f, -0.0f, std::nanf(""), -1e-7f, 1.0000001f, 0.5f};
  for (int view = 0; view < 2; ++view) {
    for (float lod : {0.0f, 0.3f, 1.0f, 2.6f, 30.0f}) {
      const UnitTexture::Fetcher f = t.fetcher(view, lod);
      for (int i = 0; i < 400; ++i) {
        F4 u, v;
        for (int l = 0; l < 4; ++l) {
          u[l] = rng.uniform() * 1.2f - 0.1f, v[l] = rng.uniform() * 1.2f - 0.1f;
          if (rng.uniform() < 0.1f) u[l] = special[rng.next_u32() % 7];
          if (rng.uniform() < 0.1f) v[l] = special[rng.next_u32() % 7];
        }
        const float cutoff = i % 4 == 0 ? 0.0f : rng.uniform();
        const int lanes = int(rng.next_u32() % 16);
        float ga[4], al[4];
        f.fetch4(u, v, cutoff, lanes, ga, al);
        for (int l = 0; l < 4; ++l) {
          float g1 = 0.0f, a1 = 0.0f;
          if (lanes >> l & 1) f(u[l], v[l], cutoff, g1, a1);
          ASSERT_EQ(std::bit_cast<uint32_t>(ga[l]), std::bit_cast<uint32_t>(g1))
              << view << " " << lod << " " << l;
          ASSERT_EQ(std::bit_cast<uint32_t>(al[l]), std::bit_cast<uint32_t>(a1))
              << view << " " << lod << " " << l;
        }
      }
    }
  }
}

TEST(UnitTexture, Taps4AndSample4AreTheFetchHalves) {
  // For coordinates inside the image: sample4 of lane l is the exact fetch bit for bit, and where
  // taps4 leaves lane l's bit clear the fetch with that cutoff returns 0 (its bound rejects it).
  const Image a = random_gray_alpha(29, 64, 3);
  const UnitTexture t({&a});
  Rng rng(31);
  for (float lod : {0.0f, 0.3f, 1.0f, 2.6f, 30.0f}) {
    const UnitTexture::Fetcher f = t.fetcher(0, lod);
    for (int i = 0; i < 400; ++i) {
      F4 u, v;
      for (int l = 0; l < 4; ++l) u[l] = i % 8 == 0 ? float(l & 1) : rng.uniform(), v[l] = rng.uniform();
      const float cutoff = rng.uniform();
      UnitTexture::Fetcher::Taps4 taps;
      const int pass = f.taps4(u, v, cutoff, taps);
      for (int l = 0; l < 4; ++l) {
        float g0, a0, g1, a1;
        f(u[l], v[l], g0, a0);
        f(u[l], v[l], cutoff, g1, a1);
        const F4 s = f.sample4(taps, l);
        ASSERT_EQ(std::bit_cast<uint32_t>(s[0]), std::bit_cast<uint32_t>(g0)) << lod << " " << l;
        ASSERT_EQ(std::bit_cast<uint32_t>(s[1]), std::bit_cast<uint32_t>(a0)) << lod << " " << l;
        if (!(pass >> l & 1)) {
          ASSERT_EQ(a1, 0.0f) << lod << " " << l;
        } else {
          ASSERT_EQ(a1, a0) << lod << " " << l;
        }
      }
    }
  }
}

TEST(UnitTexture, SupportHoldsEveryLookupThatCanPassTheCutoff) {
  // A strand-like image: opaque only in a band. Outside the support box of a level, every lookup
  // at that level must be below the cutoff (the pattern pass crops micropolygons to the box).
  Image img(40, 64, 2, 0.0f);
  for (int y = 10; y < 50; ++y)
    for (int x = 14; x < 22; ++x) img.at(x, y, 0) = 0.5f, img.at(x, y, 1) = 0.9f;
  const UnitTexture t({&img});
  Rng rng(17);
  for (const float cutoff : {0.2f, 0.4f, 0.6f}) {
    for (int k = 0; k < t.level_count(0); ++k) {
      const UnitTexture::UvBox b = t.support(0, k, cutoff);
      if (k == 0) {
        EXPECT_LT(b.u1 - b.u0, 0.5f) << "the box is tight around the band";
        EXPECT_LT(b.v1 - b.v0, 0.8f);
      }
      for (int i = 0; i < 4000; ++i) {
        const float u = rng.uniform(), v = rng.uniform();
        if (u >= b.u0 && u <= b.u1 && v >= b.v0 && v <= b.v1) continue;
        ASSERT_LT(t.sample_level(0, k, u, v).alpha, cutoff) << "level " << k << " at " << u << ", " << v;
      }
    }
  }
  const UnitTexture::UvBox all = t.support(0, 0, 0.0f);
  EXPECT_EQ(all.u0, 0.0f);
  EXPECT_EQ(all.u1, 1.0f);
}

TEST(UnitTexture, LodFromFootprint) {
  const Image img(64, 32, 2, 1.0f);
  const UnitTexture t({&img});
  EXPECT_EQ(t.lod(0, 1.0f / 64.0f, 0.0f), 0.0f);
  EXPECT_NEAR(t.lod(0, 4.0f / 64.0f, 0.0f), 2.0f, 1e-6f);
  EXPECT_NEAR(t.lod(0, 0.0f, 8.0f / 32.0f), 3.0f, 1e-6f);
  EXPECT_EQ(t.lod(0, 0.1f / 64.0f, 0.0f), 0.0f);  // magnified: full resolution
}

// Vertical strands `width` texels wide every `period` texels (alpha 1, gaps 0).
Image strands_image(int w, int h, int width, int period) {
  Image img(w, h, 2, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x % period < width) img.at(x, y, 0) = 0.8f, img.at(x, y, 1) = 1.0f;
  return img;
}

TEST(UnitTexture, StrandWidthIsTheMedianRunAcrossTheRows) {
  for (int width : {1, 2, 3, 5}) {
    const Image img = strands_image(64, 32, width, width + 4);
    EXPECT_EQ(UnitTexture({&img}).strand_width(), float(width)) << width;
  }
  // A few wide clumps among many thin strands: the median is the thin strands' width.
  Image img = strands_image(64, 32, 2, 6);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 20; ++x) img.at(x, y, 1) = 1.0f;
  EXPECT_EQ(UnitTexture({&img}).strand_width(), 2.0f);
  // Alpha under the threshold is no strand; an image without one has width 0.
  const Image faint(16, 16, 2, 0.4f);
  EXPECT_EQ(UnitTexture({&faint}).strand_width(), 0.0f);
}

TEST(Micropolygon, LodFromStrandWidth) {
  // The footprint rule is the footprint's level.
  EXPECT_EQ(micropolygon_lod(3.2f, 0.0f), 3.2f);
  // A strand 2 texels wide is one texel wide at level 1: sampled there when the footprint asks
  // for a coarser level, however much coarser up to kMaxSharpen.
  EXPECT_FLOAT_EQ(micropolygon_lod(3.2f, 2.0f), 1.0f);
  EXPECT_FLOAT_EQ(micropolygon_lod(2.5f, 4.0f), 2.0f);
  // Never more than kMaxSharpen levels finer than the footprint's, or the scene's own limit.
  EXPECT_FLOAT_EQ(micropolygon_lod(5.5f, 2.0f), 5.5f - kMaxSharpen);
  EXPECT_FLOAT_EQ(micropolygon_lod(3.2f, 2.0f, 0.5f), 2.7f);
  EXPECT_FLOAT_EQ(micropolygon_lod(3.2f, 2.0f, 0.0f), 3.2f);  // 0: the footprint's level
  EXPECT_FLOAT_EQ(micropolygon_lod(1.2f, 2.0f, 0.5f), 1.0f);  // the strand's level when nearer
  // Strands as wide as a pixel or wider: the footprint's level (never coarser).
  EXPECT_FLOAT_EQ(micropolygon_lod(0.5f, 2.0f), 0.5f);
  EXPECT_FLOAT_EQ(micropolygon_lod(0.0f, 8.0f), 0.0f);
  // Strands under a texel: level 0 at most.
  EXPECT_FLOAT_EQ(micropolygon_lod(2.0f, 0.5f), 0.0f);
}

// The property the strand rule is for: at the footprint's level, strands 2 texels wide and 6
// apart at 8 texels per pixel are averaged into a flat gray field (no contrast left between strand
// and gap); at the strand rule's level they stay apart, as in the image.
TEST(UnitTexture, StrandLevelKeepsTheStrandsApart) {
  const Image img = strands_image(128, 128, 2, 8);
  const UnitTexture t({&img}, false);
  auto contrast = [&](float lod) {
    float lo = 1, hi = 0;
    for (int i = 0; i < 128; ++i) {
      const float a = t.sample(0, (float(i) + 0.5f) / 128.0f, 0.5f, lod).alpha;
      lo = std::min(lo, a), hi = std::max(hi, a);
    }
    return hi - lo;
  };
  const float footprint = 3.0f;
  EXPECT_LT(contrast(footprint), 0.05f);
  EXPECT_GT(contrast(micropolygon_lod(footprint, t.strand_width())), 0.9f);
}

TEST(ImageOps, ResizeKeepsAlphaLikeAMatteAlone) {
  const Image img = random_gray_alpha(50, 31, 4);
  Image matte(50, 31, 1);
  for (size_t p = 0; p < img.pixel_count(); ++p) matte.data()[p] = img.data()[2 * p + 1];
  for (auto [w, h] : {std::pair{17, 9}, std::pair{120, 70}, std::pair{50, 31}}) {
    const Image a = resize_image(img, w, h), m = resize_image(matte, w, h);
    for (size_t p = 0; p < a.pixel_count(); ++p) ASSERT_EQ(a.data()[2 * p + 1], m.data()[p]);
  }
  // Shrinking keeps the mean.
  const Image small = resize_image(matte, 7, 5);
  double s0 = 0, s1 = 0;
  for (float v : matte.data()) s0 += v;
  for (float v : small.data()) s1 += v;
  EXPECT_NEAR(s0 / matte.pixel_count(), s1 / small.pixel_count(), 1e-5);
}

TEST(ImageOps, CropPadsWithTransparency) {
  Image img(3, 2, 2, 1.0f);
  const Image c = crop_image(img, {-1, 1, 3, 2});
  ASSERT_EQ(c.width(), 3);
  ASSERT_EQ(c.height(), 2);
  EXPECT_EQ(c.at(0, 0, 1), 0.0f);  // left of the image
  EXPECT_EQ(c.at(1, 0, 1), 1.0f);
  EXPECT_EQ(c.at(2, 0, 1), 1.0f);
  EXPECT_EQ(c.at(1, 1, 1), 0.0f);  // below it
}

}  // namespace pelt

namespace pelt {

TEST(UnitTexture, CoarseLevelsKeepTheAlphaTestCoverage) {
  // Thin opaque vertical lines one texel wide every 4 texels: coverage 1/4 at level 0. Plain
  // averaging makes level 2 a uniform alpha of 0.25, which the 0.5 test would discard entirely.
  Image img(64, 64, 2, 0.0f);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; x += 4) img.at(x, y, 0) = 1.0f, img.at(x, y, 1) = 1.0f;
  const UnitTexture plain({&img}, false), kept({&img}, true);
  auto cov = [](const UnitTexture& t, int k) {
    const auto& L = t.level(0, k);
    int n = 0;
    for (int j = 0; j < L.height; ++j)
      for (int i = 0; i < L.width; ++i)
        n += t.sample_level(0, k, (i + 0.5f) / L.width, (j + 0.5f) / L.height).alpha >= 0.5f;
    return double(n) / (L.width * L.height);
  };
  EXPECT_DOUBLE_EQ(cov(plain, 0), 0.25);
  EXPECT_DOUBLE_EQ(cov(plain, 2), 0.0);
  EXPECT_DOUBLE_EQ(cov(kept, 0), 0.25);
  EXPECT_GE(cov(kept, 1), 0.25);
  // Level 2 is uniform (one line per texel): all or nothing; the scale picks all (nearest 0.25
  // from above is 1), so the fur keeps its presence rather than vanishing.
  EXPECT_GT(cov(kept, 2), 0.2);
}

}  // namespace pelt
