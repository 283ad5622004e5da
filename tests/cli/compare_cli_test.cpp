// End-to-end tests of `pelt compare`: the JSON fields, the text report, the difference image
// (written atomically, never over an input) and the errors (exit 2, naming the file).
#include <pelt/core/rng.h>
#include <pelt/io/image_io.h>

#include <gtest/gtest.h>
#include <zlib.h>
#include <nlohmann/json.hpp>

#include "testing.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace pelt {
namespace {

using testing::run_pelt;
namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  std::string s = "'";  // appended, not "'" + ...: GCC 12 warns (-Wrestrict) on that falsely
  s += p.string();
  s += '\'';
  return s;
}

// A furry disc of `radius` over a transparent background, `gain` times as bright.
Image fur_disc(int size, float radius, float gain = 1.0f, uint64_t seed = 1) {
  Rng rng(seed);
  Image im(size, size, 4, 0.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float cx = float(x) + 0.5f - 0.5f * size, cy = float(y) + 0.5f - 0.5f * size;
      float* p = im.pixel(x, y);
      const float l = gain * (0.15f + 0.3f * rng.uniform());
      p[0] = l, p[1] = 0.9f * l, p[2] = 0.8f * l;
      p[3] = cx * cx + cy * cy <= radius * radius ? 1.0f : 0.0f;
    }
  return im;
}

// A 16-bit RGBA PNG of `im` (sRGB-encoded colour, linear alpha), written by hand: stb writes 8 bits only.
void write_png16(const fs::path& path, const Image& im) {
  std::string raw;
  auto be16 = [&](float v) {
    const unsigned c = unsigned(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
    raw += char(c >> 8), raw += char(c & 255u);
  };
  for (int y = 0; y < im.height(); ++y) {
    raw += '\0';  // filter: none
    for (int x = 0; x < im.width(); ++x) {
      const float* p = im.pixel(x, y);
      for (int c = 0; c < 3; ++c) be16(linear_to_srgb(p[c]));
      be16(p[3]);
    }
  }
  uLongf zlen = compressBound(uLong(raw.size()));
  std::string z(zlen, '\0');
  ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(z.data()), &zlen, reinterpret_cast<const Bytef*>(raw.data()),
                      uLong(raw.size()), 6),
            Z_OK);
  z.resize(zlen);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  auto u32 = [](std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 255u);
  };
  auto chunk = [&](const char* type, const std::string& data) {
    u32(png, uint32_t(data.size()));
    const std::string body = std::string(type, 4) + data;
    png += body;
    u32(png, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
  };
  std::string ihdr;
  u32(ihdr, uint32_t(im.width())), u32(ihdr, uint32_t(im.height()));
  ihdr += std::string("\x10\x06\x00\x00\x00", 5);  // 16 bits, RGBA, deflate, no filter, no interlace
  chunk("IHDR", ihdr);
  chunk("IDAT", z);
  chunk("IEND", "");
  testing::write_text(path, png);
}

std::vector<std::string> folder_names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CliCompare, JsonHasEveryMetricAndIdenticalImagesScorePerfectly) {
  testing::TempDir tmp;
  const Image a = fur_disc(64, 24);
  write_image(tmp / "a.png", a);
  write_image(tmp / "b.exr", read_image(tmp / "a.png"));  // the same picture, as linear EXR
  const auto r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.exr") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"coverage_iou", "band_iou", "ssim", "ssim_lowpass", "ssim_coarse",
                        "mean_luminance_ratio", "strand_contrast_ratio"})
    EXPECT_NEAR(j.at(k).get<double>(), 1.0, 1e-5) << k;
  for (const char* k : {"coherence_diff", "local_coherence_diff", "orientation_diff_deg", "luminance_w1"})
    EXPECT_NEAR(j.at(k).get<double>(), 0.0, 1e-5) << k;
  EXPECT_EQ(j.at("dark_outliers_px").get<int>(), 0);
  EXPECT_EQ(j.at("width").get<int>(), 64);
  EXPECT_EQ(j.at("band_source"), "reference");
  EXPECT_TRUE(j.at("body").is_null());
  EXPECT_TRUE(j.at("twin").is_null());
  EXPECT_TRUE(j.at("image_b").at("noise_fraction").is_null());
  EXPECT_EQ(j.at("settings").at("scale_px").get<int>(), 8);
  EXPECT_EQ(j.at("settings").at("coarse_px").get<int>(), 32);
  for (const char* img : {"image_a", "image_b"}) {
    const auto& s = j.at(img);
    EXPECT_EQ(s.at("key"), "alpha");
    EXPECT_GT(s.at("covered_px").get<int>(), 1500);
    for (const char* k : {"mean_luminance", "strand_contrast", "coherence", "local_coherence",
                          "orientation_deg", "black_px", "black_fraction"})
      EXPECT_TRUE(s.at(k).is_number()) << img << " " << k;
    for (const char* q : {"p1", "p5", "p25", "p50", "p75", "p95", "p99"})
      EXPECT_TRUE(s.at("quantiles").at(q).is_number());
    EXPECT_LT(s.at("quantiles").at("p1").get<double>(), s.at("quantiles").at("p99").get<double>());
  }
}

// --twin: the reference again with other noise (here: other random pixels over the same disc, all
// of its fine structure noise); its share is reported and taken out of B's strand contrast.
TEST(CliCompare, TwinReportsTheReferencesNoise) {
  testing::TempDir tmp;
  write_image(tmp / "a.png", fur_disc(64, 24, 1.0f, 1));
  write_image(tmp / "b.png", fur_disc(64, 24, 1.0f, 2));
  write_image(tmp / "b2.png", fur_disc(64, 24, 1.0f, 3));
  const std::string ab = "compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png");
  auto r = run_pelt(ab + " --twin " + quoted(tmp / "b2.png") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("twin"), (tmp / "b2.png").string());
  const auto& b = j.at("image_b");
  EXPECT_GT(b.at("noise_fraction").get<double>(), 0.8);  // nothing but noise
  EXPECT_LT(b.at("strand_contrast").get<double>(), 0.5 * b.at("strand_contrast_raw").get<double>());
  // Nothing left of B's structure: the ratio is undefined (null) or large.
  EXPECT_TRUE(j.at("strand_contrast_ratio").is_null() || j.at("strand_contrast_ratio").get<double>() > 2.0);
  EXPECT_TRUE(j.at("image_a").at("noise_fraction").is_null());  // A's twin not given
  r = run_pelt(ab + " --twin " + quoted(tmp / "b2.png") + " --twin-a " + quoted(tmp / "b2.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("reference noise"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("render noise"), std::string::npos) << r.out;
  write_image(tmp / "small.png", fur_disc(32, 12));
  r = run_pelt(ab + " --twin " + quoted(tmp / "small.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("small.png"), std::string::npos) << r.err;
}

TEST(CliCompare, SixteenBitPngReadsLikeTheFloatPicture) {
  testing::TempDir tmp;
  const Image a = fur_disc(48, 18);
  write_png16(tmp / "a16.png", a);
  ASSERT_EQ(read_image(tmp / "a16.png").channels(), 4);
  write_image(tmp / "a.exr", a);
  const auto r = run_pelt("compare " + quoted(tmp / "a16.png") + " " + quoted(tmp / "a.exr") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("coverage_iou").get<double>(), 1.0);
  EXPECT_GT(j.at("ssim").get<double>(), 0.9999);
  EXPECT_NEAR(j.at("mean_luminance_ratio").get<double>(), 1.0, 1e-4);
  EXPECT_EQ(j.at("image_a").at("key"), "alpha");
}

TEST(CliCompare, TextReportBodyBandAndDarkerRender) {
  testing::TempDir tmp;
  write_image(tmp / "a.png", fur_disc(64, 20, 0.5f));  // no fuzz past the body, half as bright
  write_image(tmp / "b.png", fur_disc(64, 24));
  write_image(tmp / "body.png", fur_disc(64, 20));
  auto r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png") + " --body " +
                    quoted(tmp / "body.png") + " --scale 4 --band 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("coverage: alpha"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of the body's outline"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SSIM coarse"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(16 px blocks)"), std::string::npos) << r.out;  // coarse = 4 x scale
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png") + " --body " +
               quoted(tmp / "body.png") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("band_source"), "body");
  EXPECT_LT(j.at("band_iou").get<double>(), j.at("coverage_iou").get<double>());
  EXPECT_EQ(j.at("beyond_body_a").get<double>(), 0.0);
  EXPECT_GT(j.at("beyond_body_b").get<double>(), 300.0);
  EXPECT_NEAR(j.at("mean_luminance_ratio").get<double>(), 0.5, 0.02);
  EXPECT_GT(j.at("dark_outliers_px").get<int>(), 10);  // half as bright: many pixels below B's darkest 1 %
}

TEST(CliCompare, DifferenceImageIsWrittenAtomicallyAndNeverOverAnInput) {
  testing::TempDir tmp;
  write_image(tmp / "a.png", fur_disc(48, 16, 1.5f));
  write_image(tmp / "b.png", fur_disc(48, 16));
  auto r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png") + " --diff " +
                    quoted(tmp / "d.png") + " -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + (tmp / "d.png").string()), std::string::npos) << r.out;
  const Image d = read_image(tmp / "d.png");
  EXPECT_EQ(d.width(), 48);
  const float* c = d.pixel(24, 24);
  EXPECT_GT(c[0], c[2]);  // A brighter
  EXPECT_EQ(folder_names(tmp.path()), (std::vector<std::string>{"a.png", "b.png", "d.png"}));
  // Onto an input: refused, the input untouched.
  const std::string before = testing::read_text(tmp / "b.png");
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png") + " --diff " +
               quoted(tmp / "b.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("pelt: error: " + (tmp / "b.png").string() + ": "), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(tmp / "b.png"), before);
  // Into a folder that does not exist: exit 2, no report.
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "b.png") + " --diff " +
               quoted(tmp / "no" / "d.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(folder_names(tmp.path()), (std::vector<std::string>{"a.png", "b.png", "d.png"}));
}

TEST(CliCompare, BadInputsExitTwoNamingTheFile) {
  testing::TempDir tmp;
  write_image(tmp / "a.png", fur_disc(32, 10));
  write_image(tmp / "small.png", fur_disc(16, 5));
  testing::write_text(tmp / "junk.png", "not an image");
  auto r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "small.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "small.png").string() + ": is 16 x 16 pixels but " +
                       (tmp / "a.png").string() + " is 32 x 32: the images must be the same size\n");
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "a.png") + " --body " +
               quoted(tmp / "small.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find((tmp / "small.png").string() + ": is 16 x 16"), std::string::npos) << r.err;
  r = run_pelt("compare " + quoted(tmp / "junk.png") + " " + quoted(tmp / "a.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("pelt: error: " + (tmp / "junk.png").string() + ": ", 0), 0u) << r.err;
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "missing.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("pelt: error: " + (tmp / "missing.png").string() + ": ", 0), 0u) << r.err;
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "a.png") + " --key green");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--key: expected auto, alpha, none or #rrggbb, got 'green'"), std::string::npos)
      << r.err;
  r = run_pelt("compare " + quoted(tmp / "a.png") + " " + quoted(tmp / "a.png") + " --scale 0");
  EXPECT_EQ(r.status, 2);
  r = run_pelt("compare " + quoted(tmp / "a.png"));
  EXPECT_EQ(r.status, 2);
}

}  // namespace
}  // namespace pelt
