// The gallery stays true: every picture in docs/gallery/ is listed in manifest.tsv (written by
// scripts/gallery.sh) with the `pelt render` arguments that draw each of its regions; each entry is
// rendered again with the built binary and must match the committed picture. A change that alters
// what pelt draws fails here until `bash scripts/gallery.sh` is run and the pictures committed.

#include <pelt/core/image.h>
#include <pelt/io/image_io.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace pelt {
namespace {

namespace fs = std::filesystem;

// The renders are deterministic, so the binary that made the gallery reproduces it exactly; the
// margin is for other CPUs' rounding. A visible change of the look (a different default, a shading
// fix) is far below it: turning the view blending on, for example, gives about 27 dB.
constexpr double kMinPsnr = 40.0;

const fs::path kGallery = fs::path(PELT_SOURCE_DIR) / "docs/gallery";

struct Entry {
  std::string file;
  int x = 0, y = 0, w = 0, h = 0;
  std::string args;
  // A close-up (optional 7th column "CX,CY,CW,CH,S"): the region (CX, CY, CW, CH) of the render,
  // each pixel repeated S x S times, is what (X, Y, W, H) of FILE shows.
  bool crop = false;
  int cx = 0, cy = 0, cw = 0, ch = 0, scale = 1;
  int line = 0;
};

// The close-up of an entry: its crop of `img`, enlarged by pixel repetition.
Image close_up(const Image& img, const Entry& e) {
  Image out(e.cw * e.scale, e.ch * e.scale, img.channels());
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const float* p = img.pixel(e.cx + x / e.scale, e.cy + y / e.scale);
      std::copy(p, p + img.channels(), out.pixel(x, y));
    }
  return out;
}

std::vector<Entry> load_manifest() {
  std::vector<Entry> entries;
  std::ifstream in(kGallery / "manifest.tsv");
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(text);
    for (std::string col; std::getline(ss, col, '\t');) f.push_back(col);
    Entry e;
    e.line = line;
    if (f.size() == 7) {
      char comma[4];
      std::stringstream cs(f[6]);
      e.crop = bool(cs >> e.cx >> comma[0] >> e.cy >> comma[1] >> e.cw >> comma[2] >> e.ch >> comma[3] >> e.scale) &&
               e.cw > 0 && e.ch > 0 && e.scale > 0;
      if (!e.crop) f.clear();  // malformed
    }
    if (f.size() == 6 || f.size() == 7) {
      e.file = f[0];
      e.x = std::stoi(f[1]);
      e.y = std::stoi(f[2]);
      e.w = std::stoi(f[3]);
      e.h = std::stoi(f[4]);
      e.args = f[5];
    }
    entries.push_back(e);  // a malformed line is kept with an empty file name and fails its test
  }
  return entries;
}

// PSNR of the sRGB-encoded colour over black, and alpha, of `region` of `a` against all of `b`.
double region_psnr(const Image& a, int x0, int y0, const Image& b) {
  const Image ra = a.converted(4), rb = b.converted(4);
  double se = 0;
  size_t n = 0;
  for (int y = 0; y < rb.height(); ++y)
    for (int x = 0; x < rb.width(); ++x) {
      const float *p = ra.pixel(x0 + x, y0 + y), *q = rb.pixel(x, y);
      for (int c = 0; c < 4; ++c) {
        const float pa = c < 3 ? linear_to_srgb(std::clamp(p[c] * p[3], 0.0f, 1.0f)) : p[3];
        const float qa = c < 3 ? linear_to_srgb(std::clamp(q[c] * q[3], 0.0f, 1.0f)) : q[3];
        se += double(pa - qa) * double(pa - qa);
        ++n;
      }
    }
  const double mse = se / double(std::max<size_t>(n, 1));
  return mse <= 0 ? 99.0 : 10.0 * std::log10(1.0 / mse);
}

class GalleryEntry : public ::testing::TestWithParam<Entry> {};

TEST_P(GalleryEntry, MatchesWhatTheBinaryDraws) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the gallery; under the sanitizers it only costs time";
#endif
  const Entry& e = GetParam();
  ASSERT_FALSE(e.file.empty()) << "manifest.tsv line " << e.line << " is malformed";
  const Image committed = read_image(kGallery / e.file);
  ASSERT_LE(e.x + e.w, committed.width()) << e.file;
  ASSERT_LE(e.y + e.h, committed.height()) << e.file;
  testing::TempDir tmp;
  const fs::path out = tmp / "render.png";
  const auto r = testing::run_pelt_in(PELT_SOURCE_DIR,
                                      "render " + e.args + " -q -o " + testing::shell_quote(out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  Image now = read_image(out);
  if (e.crop) {
    ASSERT_LE(e.cx + e.cw, now.width()) << e.file;
    ASSERT_LE(e.cy + e.ch, now.height()) << e.file;
    now = close_up(now, e);
  }
  ASSERT_EQ(now.width(), e.w) << e.file;
  ASSERT_EQ(now.height(), e.h) << e.file;
  const double p = region_psnr(committed, e.x, e.y, now);
  EXPECT_GE(p, kMinPsnr) << e.file << " at (" << e.x << ", " << e.y << ") no longer shows what `pelt render "
                         << e.args << "` draws (PSNR " << p
                         << " dB): run `bash scripts/gallery.sh` and commit";
}

std::string entry_name(const ::testing::TestParamInfo<Entry>& info) {
  std::string n = info.param.file.empty() ? "malformed" : fs::path(info.param.file).stem().string();
  n += '_';
  n += std::to_string(info.param.x);
  std::replace_if(
      n.begin(), n.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
  return n + "_line" + std::to_string(info.param.line);
}

INSTANTIATE_TEST_SUITE_P(Manifest, GalleryEntry, ::testing::ValuesIn(load_manifest()), entry_name);

TEST(Gallery, EveryPictureAndExampleIsInTheManifest) {
  const auto entries = load_manifest();
  ASSERT_FALSE(entries.empty()) << "docs/gallery/manifest.tsv is missing or empty";
  std::set<std::string> listed, scenes;
  for (const auto& e : entries) {
    listed.insert(e.file);
    scenes.insert(e.args);
  }
  for (const auto& f : fs::directory_iterator(kGallery)) {
    if (f.path().extension() == ".png") {
      EXPECT_TRUE(listed.count(f.path().filename().string()))
          << f.path().filename() << " is in docs/gallery/ but not in manifest.tsv: stale or hand-made";
    }
  }
  for (const auto& f : fs::directory_iterator(fs::path(PELT_SOURCE_DIR) / "examples")) {
    if (f.path().extension() != ".json") continue;
    const std::string args = testing::shell_quote("examples/" + f.path().filename().string());
    EXPECT_TRUE(scenes.count(args)) << "examples/" << f.path().filename().string()
                                    << " has no gallery picture";
  }
}

}  // namespace
}  // namespace pelt
