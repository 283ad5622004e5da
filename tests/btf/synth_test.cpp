// BTF synthesis from the strand model, the bundled BTFs, and `pelt btf synth|disc`.
#include <gtest/gtest.h>

#include <pelt/btf/pbtf.h>
#include <pelt/btf/synth.h>
#include <pelt/btf/table.h>
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>

#include "testing.h"

#include <algorithm>
#include <cstdio>

namespace fs = std::filesystem;

namespace pelt {
namespace {

// Small renders keep the suite quick; 16 x 16 pixels per image still resolve the fibres' shading.
LowPassBtf synth(const std::string& preset, bool shadows = true, int k = 1, int size = 16) {
  BtfSynthOptions o;
  o.preset = preset;
  o.size = size;
  o.k = k;
  o.self_shadowing = shadows;
  return synthesize_btf(o);
}

double mean(const LowPassBtf& b) {
  double s = 0;
  for (float v : b.data()) s += v;
  return s / double(b.data().size());
}

int index_of(const std::vector<HemiDirection>& d, float theta, float phi) {
  for (size_t i = 0; i < d.size(); ++i) {
    if (d[i].theta_deg == theta && d[i].phi_deg == phi) return int(i);
  }
  return -1;
}

// Each synthesis renders 6,561 images (and ctest runs every test in its own process), so the
// checks that need the same BTFs share one test.
TEST(Synth, FurUsesTheUboSamplingSelfShadowsAndIsAnisotropic) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the synthesis; under the sanitizers it costs minutes (the same "
                  "code runs in "
                  "the smaller synthesis tests)";
#endif
  const LowPassBtf shadowed = synth("fur", true), lit = synth("fur", false);
  const LowPassBtf& a = shadowed;
  ASSERT_EQ(a.view_count(), 81);
  ASSERT_EQ(a.light_count(), 81);
  EXPECT_EQ(a.k(), 1);
  EXPECT_EQ(a.views()[80].theta_deg, 75);
  for (float v : a.data()) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
  }
  EXPECT_GT(mean(a), 0.01);
  EXPECT_NE(a.description.find("preset fur"), std::string::npos);
  // Shadowing between fibres only removes light.
  size_t darker = 0;
  for (size_t i = 0; i < lit.data().size(); ++i) {
    EXPECT_LE(shadowed.data()[i], lit.data()[i] + 1e-3f) << i;
    darker += shadowed.data()[i] < lit.data()[i] - 1e-3f;
  }
  EXPECT_GT(darker, lit.data().size() / 2);
  EXPECT_LT(mean(shadowed), 0.95 * mean(lit));
  // The tilt breaks the symmetry between azimuths: the same view and light turned by 180 degrees
  // about the normal (with the tilt along +x) look different for fur.
  const auto& d = shadowed.views();
  const int v0 = index_of(d, 45, 0), v1 = index_of(d, 45, 180);
  const int l0 = index_of(d, 45, 180), l1 = index_of(d, 45, 0);
  ASSERT_GE(std::min({v0, v1, l0, l1}), 0);
  const Vec3 x = shadowed.sample(0, 0, v0, l0), y = shadowed.sample(0, 0, v1, l1);
  EXPECT_GT(std::abs(x.x - y.x), 0.05f * std::max(x.x, y.x)) << x.x << " vs " << y.x;
}

TEST(Synth, CommandLineMatchesTheLibraryOnAnyThreadCount) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the synthesis; under the sanitizers it costs minutes (the same "
                  "code runs in "
                  "the smaller synthesis tests)";
#endif
  testing::TempDir tmp;
  const std::string out = (tmp / "towel.pbtf").string();
  const auto r =
      testing::run_pelt("btf synth --preset towel --size 8 --lowpass 2 --threads 1 -q -o '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("81 views x 81 lights = 6561 images of 8 x 8 pixels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("before:   1,259,712 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("after:    157,464 bytes (153.8 KiB) as float16 at K = 2"), std::string::npos)
      << r.out;
  const LowPassBtf file = read_pbtf(out);
  const LowPassBtf k2 =
      synth("towel", true, 2, 8);  // 8 pixels: a quarter of the work (this test is the slowest under ASan)
  ASSERT_EQ(file.data().size(), k2.data().size());
  for (size_t i = 0; i < k2.data().size(); ++i) {
    ASSERT_EQ(file.data()[i], half_to_float(float_to_half(k2.data()[i]))) << "value " << i;
  }
}

TEST(Synth, FibreOptionReachesTheRendererAndChangesTheBtf) {
  testing::TempDir tmp;
  const std::string kk = (tmp / "kk.pbtf").string(), lambert = (tmp / "lambert.pbtf").string();
  auto r = testing::run_pelt("btf synth --preset fur --size 8 --fibre kajiya-kay -q -o '" + kk + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  r = testing::run_pelt("btf synth --preset fur --size 8 --fibre lambert -q -o '" + lambert + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const LowPassBtf a = read_pbtf(kk), b = read_pbtf(lambert);
  EXPECT_NE(a.description.find("kajiya-kay fibres"), std::string::npos) << a.description;
  EXPECT_NE(b.description.find("lambert fibres"), std::string::npos) << b.description;
  // The energy-conserving fibre is darker on average (about a third of Kajiya–Kay's diffuse
  // term, part of it given back by multiple scattering) and falls off as the light moves
  // behind the fibres.
  EXPECT_LT(mean(b), 0.8 * mean(a)) << mean(b) << " vs " << mean(a);
  EXPECT_GT(mean(b), 0.2 * mean(a)) << mean(b) << " vs " << mean(a);
  r = testing::run_pelt("btf synth --preset fur --size 8 --fibre marschner -o '" + (tmp / "x.pbtf").string() +
                        "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown fibre model 'marschner' (choose chiang, kajiya-kay or lambert)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.pbtf"));
}

// The Chiang fibre (issue 20.4): reachable by name, and its fur scatters forwards — over the
// views at 75°, a light at 75° opposite the eye gives several times what the same light gives on
// the eye's side, as in the acquired fur (0.86 against 0.11 on average; size 64: 0.61 against
// 0.10; Kajiya–Kay 0.21 against 0.25; docs/btf.md, "Session 12").
TEST(Synth, ChiangFibreScattersFurForwards) {
  testing::TempDir tmp;
  const std::string out = (tmp / "chiang.pbtf").string();
  const auto r = testing::run_pelt("btf synth --preset fur --size 8 --fibre chiang -q -o '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const LowPassBtf b = read_pbtf(out);
  EXPECT_NE(b.description.find("chiang fibres"), std::string::npos) << b.description;
  double opposite = 0.0, same = 0.0;
  for (int k = 0; k < 24; ++k) {
    const float phi = 15.0f * float(k);
    const Vec3 v = direction_from_angles(75, phi);
    opposite += b.eval(Vec2(0.5f), v, direction_from_angles(75, phi + 180.0f)).y;
    same += b.eval(Vec2(0.5f), v, direction_from_angles(75, phi)).y;
  }
  EXPECT_GT(opposite, 3.0 * same);
  EXPECT_LT(opposite / 24.0, 1.0);
}

TEST(Synth, UnknownPresetIsAUsageError) {
  BtfSynthOptions o;
  o.preset = "velvet";
  EXPECT_THROW(synthesize_btf(o), UsageError);
}

// The acquired fur (scripts/make_acquired.sh): the 81 UBO2003 views, 177 lights down to 20 degrees
// below the horizon, said to come from pelt acquire; lit from overhead and still lit from below
// the horizon.
TEST(Bundled, AcquiredFurSamplesLightBelowTheHorizon) {
  const LowPassBtf b = read_pbtf(testing::data_dir() / "btf" / "fur_acquired.pbtf");
  EXPECT_EQ(b.view_count(), 81);
  EXPECT_EQ(b.light_count(), 177);
  EXPECT_TRUE(b.lights_below_horizon());
  EXPECT_FLOAT_EQ(b.light_fade_start_deg(), 110.0f);
  EXPECT_NE(b.description.find("Cycles acquisition of fur (pelt acquire"), std::string::npos)
      << b.description;
  const Vec3 v(0, 0, 1);
  EXPECT_GT(b.eval(Vec2(0.5f), v, Vec3(0, 0, 1)).y, 0.05f);
  EXPECT_GT(b.eval(Vec2(0.5f), v, direction_from_angles(100, 0)).y, 0.0f);
}

TEST(Bundled, FurCarpetTowelAreValidUboBtfs) {
  for (const char* name : {"fur", "carpet", "towel"}) {
    const fs::path p = testing::data_dir() / "btf" / (std::string(name) + ".pbtf");
    PbtfInfo info;
    const LowPassBtf b = read_pbtf(p, &info);
    EXPECT_EQ(b.view_count(), 81) << name;
    EXPECT_EQ(b.light_count(), 81) << name;
    EXPECT_LE(info.file_bytes, 400u * 1024) << name;
    EXPECT_NE(b.description.find(std::string("preset ") + name), std::string::npos) << b.description;
    EXPECT_GT(mean(b), 0.02) << name;
    // Light from overhead on a view from overhead: lit.
    EXPECT_GT(b.eval(Vec2(0.5f), Vec3(0, 0, 1), Vec3(0, 0, 1)).y, 0.02f) << name;
  }
}

TEST(Cli, BtfDiscAndSynthErrors) {
  testing::TempDir tmp;
  const std::string fur_file = (testing::data_dir() / "btf" / "fur.pbtf").string();
  auto r = testing::run_pelt("btf disc '" + fur_file + "' --view 30,90 --size 32 --marks -o '" +
                             (tmp / "d.png").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image d = read_image(tmp / "d.png");
  EXPECT_EQ(d.width(), 32);
  EXPECT_GT(d.at(12, 12, 1), 0.02f);         // inside the disc: lit
  EXPECT_NEAR(d.at(0, 0, 1), 0.08f, 0.01f);  // the corner, outside the hemisphere: background
  r = testing::run_pelt("btf synth --preset velvet -o '" + (tmp / "x.pbtf").string() + "'");
  EXPECT_EQ(r.status, 2);
  r = testing::run_pelt("btf synth --preset fur --size 8 --lowpass 16 -o '" + (tmp / "x.pbtf").string() +
                        "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--lowpass: 16 exceeds --size 8"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.pbtf"));
}

}  // namespace
}  // namespace pelt
