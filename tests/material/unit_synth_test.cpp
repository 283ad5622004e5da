// Synthetic material units (`pelt unit synth`) and the unit commands end to end.
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>
#include <pelt/material/unit_compare.h>
#include <pelt/material/unit_storage.h>
#include <pelt/material/unit_synth.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "testing.h"

namespace pelt {

using testing::run_pelt;

TEST(UnitSynth, RendersTheRequestedViewsWithSaneCoverage) {
  for (StrandPreset preset : {StrandPreset::Fur, StrandPreset::Carpet, StrandPreset::Towel}) {
    UnitSynthOptions o;
    o.preset = preset;
    o.size = 48;
    o.supersampling = 2;
    const MaterialUnit u = synth_unit(o);
    SCOPED_TRACE(strand_preset_name(preset));
    EXPECT_EQ(u.name, strand_preset_name(preset));
    EXPECT_EQ(u.kind, UnitKind::Isotropic);
    ASSERT_EQ(u.views.size(), 5u);
    ASSERT_TRUE(u.finalized());
    const float expect[] = {160, 130, 90, 40, 10};
    double gsum = 0, asum = 0;
    for (size_t i = 0; i < 5; ++i) {
      const UnitView& v = u.views[i];
      EXPECT_NEAR(degrees(v.theta), expect[i], 1e-4f);
      EXPECT_EQ(v.image.height(), 48);
      EXPECT_EQ(v.image.width(), u.views[0].image.width());  // one size for all views
      EXPECT_FLOAT_EQ(v.aspect, float(v.image.width()) / 48.0f);
      double cov = 0, border = 0, amax = 0;
      for (int y = 0; y < v.image.height(); ++y)
        for (int x = 0; x < v.image.width(); ++x) {
          const float a = v.image.at(x, y, 1), g = v.image.at(x, y, 0);
          ASSERT_TRUE(a >= 0.0f && a <= 1.0f && g >= 0.0f && g <= 1.0f);
          cov += a, amax = std::max(amax, double(a));
          gsum += g * a, asum += a;
          if (x == 0 || y == 0 || x == v.image.width() - 1 || y == v.image.height() - 1)
            border = std::max(border, double(a));
        }
      cov /= double(v.image.pixel_count());
      EXPECT_GT(cov, 0.03) << "view " << i;
      EXPECT_LT(cov, 0.7) << "view " << i;
      EXPECT_GT(amax, 0.9) << "view " << i;
      EXPECT_LT(border, 0.05) << "view " << i;  // the unit fits inside its image
      // The root is at the foot of the material: coverage in a band just above it (a towel loop
      // stands on two feet either side of its root).
      float near_root = 0.0f;
      for (float dv = 0.0f; dv <= 0.1f; dv += 0.01f)
        for (float uu = 0.0f; uu <= 1.0f; uu += 0.02f)
          near_root =
              std::max(near_root, u.texture.sample(int(i), uu, std::min(1.0f, v.root.y + dv), 0.0f).alpha);
      EXPECT_GT(near_root, 0.3f) << "view " << i;
    }
    EXPECT_NEAR(gsum / asum, 0.6, 0.03);
  }
}

TEST(UnitSynth, RootMovesUpAsTheViewTurnsAlongTheStrands) {
  UnitSynthOptions o;
  o.size = 40;
  o.supersampling = 1;
  const MaterialUnit u = synth_unit(o);
  // From the side (90°) the lock rises from the bottom; seen along it (10°) it is centred.
  EXPECT_LT(u.views[2].root.y, 0.2f);
  EXPECT_GT(u.views[4].root.y, u.views[2].root.y + 0.15f);
  for (const UnitView& v : u.views) EXPECT_FLOAT_EQ(v.root.x, 0.5f);
}

TEST(UnitSynth, AnisotropicViewsAndErrors) {
  UnitSynthOptions o;
  o.size = 24;
  o.supersampling = 1;
  o.thetas_deg = {0, 90, 180};
  o.phis_deg = {0, 120, 240};
  const MaterialUnit u = synth_unit(o);
  EXPECT_EQ(u.kind, UnitKind::Anisotropic);
  ASSERT_EQ(u.views.size(), 5u);  // one view at each pole, three around the equator
  EXPECT_NEAR(degrees(u.views[2].phi), 120.0f, 1e-4f);
  // Different azimuths see different images.
  EXPECT_NE(u.views[1].image.data(), u.views[2].image.data());
  // Deterministic for a seed.
  EXPECT_EQ(synth_unit(o).views[3].image.data(), u.views[3].image.data());
  o.seed = 9;
  EXPECT_NE(synth_unit(o).views[3].image.data(), u.views[3].image.data());

  auto expect_usage = [](UnitSynthOptions bad, const std::string& msg) {
    try {
      synth_unit(bad);
      ADD_FAILURE() << msg;
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()), msg);
    }
  };
  UnitSynthOptions bad;
  bad.thetas_deg = {90, 40, 90};
  expect_usage(bad, "--angles: 90 is given twice");
  bad.thetas_deg = {190};
  expect_usage(bad, "--angles: expected view angles in [0, 180] degrees, got 190");
  bad.thetas_deg = {};
  expect_usage(bad, "--angles: no view angles given");
  bad.thetas_deg = {90};
  bad.size = 4;
  expect_usage(bad, "--size: expected a height in [8, 4096] pixels, got 4");
  bad.size = 16;
  bad.thetas_deg = {90, 0};
  bad.phis_deg = {0, 360};
  expect_usage(bad, "--angles, --phi: theta 90, phi 360 is the same view as theta 90, phi 0");
}

// Issue 20, point 4: unit synth's default (Chiang's fibre with its calibrated fill) is closer to a
// Cycles acquisition of the same strands under the same lights than the Kajiya-Kay fibre the
// bundled units use: the gray's view dependence on every preset, and over the three measures
// together (docs/units.md, "Comparing units": 0.112 / 0.543 / 0.284 against 0.417 / 0.411 / 0.295
// on fur when written).
TEST(UnitSynth, TheDefaultIsCloserToTheAcquisitionThanKajiyaKay) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the synthesis; under the sanitizers it only costs time";
#endif
  for (const auto& [preset, name] :
       {std::pair{StrandPreset::Fur, "fur"}, std::pair{StrandPreset::Carpet, "carpet"},
        std::pair{StrandPreset::Towel, "towel"}}) {
    const MaterialUnit acquired = load_unit(testing::test_data_dir() / "acquired_key" / name);
    UnitSynthOptions o;
    o.preset = preset;
    const UnitComparison d = compare_units(synth_unit(o), acquired);
    o.fibre = FibreModel::KajiyaKay;
    const UnitComparison kk = compare_units(synth_unit(o), acquired);
    std::printf("%s: default %.3f %.3f %.3f, kajiya-kay %.3f %.3f %.3f\n", name, d.view_gray_log,
                d.contrast_log, d.profile_l1, kk.view_gray_log, kk.contrast_log, kk.profile_l1);
    EXPECT_LT(d.view_gray_log, 0.6 * kk.view_gray_log) << name;
    EXPECT_LT(d.view_gray_log + d.contrast_log + d.profile_l1,
              kk.view_gray_log + kk.contrast_log + kk.profile_l1)
        << name;
  }
}

// --fill reaches the renderer, and a fill other than the fibre's own is named in the description.
TEST(UnitSynth, TheFillIsTheUnshadowedShare) {
  EXPECT_EQ(default_fill(FibreModel::Chiang), 0.03f);
  EXPECT_EQ(default_fill(FibreModel::KajiyaKay), 0.25f);
  UnitSynthOptions o;
  o.size = 32, o.supersampling = 1, o.thetas_deg = {90};
  const MaterialUnit a = synth_unit(o);
  o.fill = 0.5f;
  const MaterialUnit b = synth_unit(o);
  EXPECT_EQ(a.description.find("--fill"), std::string::npos) << a.description;
  EXPECT_NE(b.description.find("--fill 0.5"), std::string::npos) << b.description;
  // Gray is scaled to a mean of 0.6 either way; more unshadowed light flattens it.
  auto spread = [](const MaterialUnit& u) {
    const Image& im = u.views[0].image;
    double s = 0, s2 = 0, w = 0;
    for (size_t p = 0; p < im.pixel_count(); ++p) {
      const double g = im.data()[2 * p], al = im.data()[2 * p + 1];
      s += al * g, s2 += al * g * g, w += al;
    }
    return std::sqrt(std::max(0.0, s2 / w - (s / w) * (s / w)));
  };
  EXPECT_LT(spread(b), 0.9 * spread(a));
}

TEST(UnitCli, SynthInfoSheet) {
  testing::TempDir tmp;
  auto r = run_pelt("unit synth --preset towel --size 24 --supersampling 1 --angles 150,90,30 -q -o " +
                    (tmp / "towel").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("isotropic unit towel, 3 views"), std::string::npos) << r.out;
  r = run_pelt("unit info " + (tmp / "towel").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("kind:   isotropic"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("views:  3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  1   90.0  view01_t090.png"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x24"), std::string::npos) << r.out;
  r = run_pelt("unit synth --preset fur --size 16 --supersampling 1 --angles 90 --phi 0,180 -q -o " +
               (tmp / "aniso").string());
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_pelt("unit info " + (tmp / "aniso").string());
  EXPECT_NE(r.out.find("kind:   anisotropic"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("180.0"), std::string::npos) << r.out;
  r = run_pelt("unit sheet " + (tmp / "towel").string() + " " + (tmp / "aniso").string() +
               " --height 32 -o " + (tmp / "sheet.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Image sheet = read_image(tmp / "sheet.png");
  EXPECT_GT(sheet.width(), 3 * 16);
  EXPECT_GT(sheet.height(), 2 * 32);

  // --fibre reaches the renderer: the other model (the default is chiang) gives other pictures.
  r = run_pelt(
      "unit synth --preset towel --size 24 --supersampling 1 --angles 150,90,30 --fibre lambert -q -o " +
      (tmp / "towel_kk").string());
  ASSERT_EQ(r.status, 0) << r.err;
  {
    const Image a = read_image(tmp / "towel" / "view01_t090.png"),
                b = read_image(tmp / "towel_kk" / "view01_t090.png");
    ASSERT_EQ(a.data().size(), b.data().size());
    double diff = 0.0;
    for (size_t i = 0; i < a.data().size(); ++i) diff += std::abs(a.data()[i] - b.data()[i]);
    EXPECT_GT(diff / double(a.data().size()), 0.005);
  }
  r = run_pelt("unit synth --fibre marschner -o " + (tmp / "x").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown fibre model 'marschner'"), std::string::npos) << r.err;

  // Errors: exit 2 with a message.
  r = run_pelt("unit synth --preset velvet -o " + (tmp / "x").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("velvet"), std::string::npos) << r.err;
  r = run_pelt("unit synth --angles 90,90 -o " + (tmp / "x").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "pelt: error: --angles: 90 is given twice");
  r = run_pelt("unit info " + (tmp / "nope").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "nope").string() + ": no such material unit folder\n");
  r = run_pelt("unit");
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp / "x"));
}

}  // namespace pelt
