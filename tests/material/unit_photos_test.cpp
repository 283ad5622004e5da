// Material units from photographs (§4.1): mattes, keying, cropping, on the bundled lemur picture.
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>
#include <pelt/material/unit_photos.h>
#include <pelt/material/unit_storage.h>

#include <gtest/gtest.h>

#include <cstdio>

#include "testing.h"

namespace fs = std::filesystem;

namespace pelt {

namespace {

using testing::run_pelt;

fs::path lemur() {
  return testing::data_dir() / "photos" / "lemur.png";
}
fs::path lemur_matte() {
  return testing::data_dir() / "photos" / "lemur_alpha.png";
}

Image alpha_of(const Image& ga) {
  Image a(ga.width(), ga.height(), 1);
  for (size_t p = 0; p < ga.pixel_count(); ++p) a.data()[p] = ga.data()[2 * p + 1];
  return a;
}

// A picture: a backdrop of `bg` (linear RGB) with a soft-edged disc of gray `fg`.
Image disc_picture(int w, int h, const Vec3& bg, float fg, Image* true_alpha) {
  Image img(w, h, 3);
  Image a(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = std::hypot(float(x) + 0.5f - 0.5f * w, float(y) + 0.5f - 0.6f * h);
      const float al = std::clamp(0.3f * float(h) - d + 0.5f, 0.0f, 1.0f);
      a.at(x, y, 0) = al;
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = al * fg + (1.0f - al) * bg[c];
    }
  if (true_alpha) *true_alpha = a;
  return img;
}

}  // namespace

TEST(UnitPhotos, LemurWithItsMatteKeepsTheMatteExactly) {
  testing::TempDir tmp;
  const auto r = run_pelt("unit from-photos '" + lemur().string() + "' --angles 90 --matte '" +
                          lemur_matte().string() + "' --size 96 -q -o " + (tmp / "lemur").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const MaterialUnit u = load_unit(tmp / "lemur");
  ASSERT_EQ(u.views.size(), 1u);
  const UnitView& v = u.views[0];
  EXPECT_EQ(v.source, "lemur.png");
  EXPECT_EQ(v.image.height(), 96);
  // The output alpha is the matte after the same crop and resize (to 8-bit precision).
  const Image matte = read_image_data(lemur_matte()).converted(1);
  const Image expected = resize_image(crop_image(matte, v.crop), v.image.width(), v.image.height());
  float worst = 0.0f;
  for (size_t p = 0; p < expected.pixel_count(); ++p)
    worst = std::max(worst, std::abs(expected.data()[p] - v.image.data()[2 * p + 1]));
  EXPECT_LE(worst, 0.5f / 255.0f + 1e-6f);
  // The crop holds all of the matte, keeps its aspect, and centres the root.
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  for (int y = 0; y < matte.height(); ++y)
    for (int x = 0; x < matte.width(); ++x)
      if (matte.at(x, y, 0) > 2.0f / 255.0f)
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  EXPECT_LE(v.crop.x, x0);
  EXPECT_LE(v.crop.y, y0);
  EXPECT_GT(v.crop.x + v.crop.w, x1);
  EXPECT_GT(v.crop.y + v.crop.h, y1);
  EXPECT_NEAR(v.aspect, float(v.crop.w) / float(v.crop.h), 1e-4f);
  EXPECT_NEAR(float(v.image.width()) / 96.0f, v.aspect, 0.5f / 96.0f + 1e-4f);
  EXPECT_NEAR(v.root.x, 0.5f, 1.0f / float(v.crop.w));
  EXPECT_LT(v.root.y, 0.1f);  // the lemur sits at the bottom of the picture
  // Gray is the luminance of the photo's colour where the matte is opaque.
  const Image photo = read_image(lemur());
  int checked = 0;
  for (int y = 0; y < v.image.height(); y += 7)
    for (int x = 0; x < v.image.width(); x += 7) {
      if (v.image.at(x, y, 1) < 0.999f) continue;
      ++checked;
      EXPECT_GE(v.image.at(x, y, 0), 0.0f);
      EXPECT_LE(v.image.at(x, y, 0), 1.0f);
    }
  EXPECT_GT(checked, 20);
  double gsum = 0, ref = 0, asum = 0;
  const Image gray_photo = photo.converted(1);
  const Image ref_gray = resize_image(crop_image(gray_photo, v.crop), v.image.width(), v.image.height());
  for (size_t p = 0; p < ref_gray.pixel_count(); ++p) {
    const float a = v.image.data()[2 * p + 1];
    gsum += a * v.image.data()[2 * p], ref += a * ref_gray.data()[p], asum += a;
  }
  EXPECT_NEAR(gsum / asum, ref / asum, 0.02);
}

TEST(UnitPhotos, LemurAutomaticKeyingAgainstTheMatte) {
  const Image rgb = read_image(lemur()).converted(3);
  const Image matte = read_image_data(lemur_matte()).converted(1);
  const BorderKey k = key_border(rgb);
  const double iou = alpha_iou(k.alpha, matte);
  std::printf("lemur: automatic keying vs matte, IoU at alpha 0.5 = %.4f\n", iou);
  ::testing::Test::RecordProperty("lemur_auto_key_iou", std::to_string(iou));
  EXPECT_GT(iou, 0.90);  // measured 0.9255
  // Soft edges: a band of partial alpha, not a hard cut.
  size_t partial = 0;
  for (float a : k.alpha.data()) partial += a > 0.1f && a < 0.9f;
  EXPECT_GT(partial, 1000u);
  // The whole path: the unit's alpha against the matte after the same crop.
  const PhotoUnitOptions opt{
      {PhotoView{lemur(), {}, 90.0f, 0.0f}}, false, "auto", 128, std::nullopt, "lemur"};
  const MaterialUnit u = unit_from_photos(opt);
  const UnitView& v = u.views[0];
  const Image m = resize_image(crop_image(matte, v.crop), v.image.width(), v.image.height());
  const double unit_iou = alpha_iou(alpha_of(v.image), m);
  std::printf("lemur: unit alpha vs matte after the same crop, IoU = %.4f\n", unit_iou);
  EXPECT_GT(unit_iou, 0.90);
}

TEST(UnitPhotos, KeyColourAndUnmixing) {
  Image truth;
  const Vec3 green(0.0f, 1.0f, 0.0f);
  const Image img = disc_picture(80, 60, green, 0.3f, &truth);
  const Image a = key_color(img, parse_hex_color("#00ff00"));
  EXPECT_EQ(a.at(2, 2, 0), 0.0f);    // backdrop
  EXPECT_EQ(a.at(40, 36, 0), 1.0f);  // material
  EXPECT_GT(alpha_iou(a, truth), 0.95);
  // With the true alpha, unmixing recovers the material's colour on its soft edge.
  Image bg(80, 60, 3);
  for (size_t p = 0; p < bg.pixel_count(); ++p) bg.data()[3 * p + 1] = 1.0f;
  const Image fg = unmix_background(img, truth, bg);
  for (size_t p = 0; p < fg.pixel_count(); ++p) {
    if (truth.data()[p] > 0.05f) {
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(fg.data()[3 * p + size_t(c)], 0.3f, 1e-4f);
    }
  }
  EXPECT_EQ(parse_hex_color("FF8000"), Vec3(1.0f, 128.0f / 255.0f, 0.0f));
  for (const char* bad : {"#12345", "#12345g", "", "red"}) {
    try {
      parse_hex_color(bad);
      ADD_FAILURE() << bad;
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("--key: expected auto, alpha or a colour #rrggbb, got '") + bad + "'");
    }
  }
}

TEST(UnitPhotos, AutoKeyOnAPlainBackdrop) {
  Image truth;
  const Image img = disc_picture(90, 70, Vec3(0.05f, 0.08f, 0.4f), 0.7f, &truth);
  const BorderKey k = key_border(img);
  EXPECT_GT(alpha_iou(k.alpha, truth), 0.95);
  ASSERT_FALSE(k.backdrop.empty());
  EXPECT_NEAR(k.backdrop[0].z, 0.4f, 0.01f);
}

TEST(UnitPhotos, ViewsShareOneScaleAndTheirOwnAlpha) {
  testing::TempDir tmp;
  // Two RGBA pictures of different sizes with their own alpha; a given root.
  Image a(60, 40, 4, 0.0f), b(50, 90, 4, 0.0f);
  for (int y = 10; y < 30; ++y)
    for (int x = 20; x < 40; ++x) a.at(x, y, 0) = a.at(x, y, 1) = a.at(x, y, 2) = 0.5f, a.at(x, y, 3) = 1.0f;
  for (int y = 5; y < 80; ++y)
    for (int x = 15; x < 35; ++x) b.at(x, y, 0) = b.at(x, y, 1) = b.at(x, y, 2) = 0.2f, b.at(x, y, 3) = 1.0f;
  write_png(tmp / "a.png", a);
  write_png(tmp / "b.png", b);
  PhotoUnitOptions opt;
  opt.photos = {{tmp / "a.png", {}, 40.0f, 0.0f}, {tmp / "b.png", {}, 130.0f, 0.0f}};
  opt.key = "alpha";
  opt.size = 32;
  const MaterialUnit u = unit_from_photos(opt);
  ASSERT_EQ(u.views.size(), 2u);
  EXPECT_EQ(u.views[0].crop.w, u.views[1].crop.w);
  EXPECT_EQ(u.views[0].crop.h, u.views[1].crop.h);
  EXPECT_EQ(u.views[0].image.width(), u.views[1].image.width());
  for (int i = 0; i < 2; ++i) {
    const Image& src = i == 0 ? a : b;
    Image alpha(src.width(), src.height(), 1);
    for (size_t p = 0; p < src.pixel_count(); ++p) alpha.data()[p] = src.data()[4 * p + 3];
    const UnitView& v = u.views[size_t(i)];
    const Image expected = resize_image(crop_image(alpha, v.crop), v.image.width(), v.image.height());
    for (size_t p = 0; p < expected.pixel_count(); ++p)
      ASSERT_NEAR(v.image.data()[2 * p + 1], expected.data()[p], 1e-5f);
  }
  // A given root: the centre of the picture's bottom edge.
  opt.root = Vec2(0.5f, 1.0f);
  const MaterialUnit r = unit_from_photos(opt);
  EXPECT_NEAR(r.views[0].root.x, 0.5f, 0.02f);
  EXPECT_NEAR(float(r.views[0].crop.x) + 0.5f * float(r.views[0].crop.w), 30.0f, 1.0f);
}

TEST(UnitPhotos, Errors) {
  testing::TempDir tmp;
  write_png(tmp / "rgb.png", Image(20, 10, 3, 0.5f));
  write_png_data(tmp / "small_matte.png", Image(10, 10, 1, 1.0f));
  auto err = [&](const std::string& args) {
    const auto r = run_pelt("unit from-photos " + args + " -q -o " + (tmp / "out").string());
    EXPECT_EQ(r.status, 2) << args;
    return r.err.substr(0, r.err.find('\n'));
  };
  const std::string rgb = (tmp / "rgb.png").string();
  EXPECT_EQ(err(rgb + " --angles 90 --matte " + (tmp / "small_matte.png").string()),
            "pelt: error: " + (tmp / "small_matte.png").string() +
                ": the matte is 10x10 pixels but its picture " + rgb + " is 20x10");
  EXPECT_EQ(err(rgb + " --angles 90 --key alpha"),
            "pelt: error: " + rgb + ": has no alpha channel to use (--key alpha)");
  EXPECT_EQ(err(rgb + " --angles 90"),
            "pelt: error: " + rgb + ": no material found: every pixel is transparent (alpha <= 2/255)");
  EXPECT_EQ(err(rgb + " --angles 90,40"), "pelt: error: --angles: 2 given for 1 pictures (one each)");
  EXPECT_EQ(err(rgb + " --angles 90 --key '#zz0000'"),
            "pelt: error: --key: expected auto, alpha or a colour #rrggbb, got '#zz0000'");
  EXPECT_EQ(err(rgb + " --angles 200"), "pelt: error: --angles: expected angles in [0, 180] degrees, got 200");
  EXPECT_EQ(err(rgb + " --angles 90 --root 0.5,2"),
            "pelt: error: --root: expected X,Y as fractions of the picture in [0, 1]");
  EXPECT_EQ(err((tmp / "missing.png").string() + " --angles 90"),
            "pelt: error: " + (tmp / "missing.png").string() + ": no such file");
  EXPECT_FALSE(fs::exists(tmp / "out"));
  // An output folder holding the input picture is refused.
  fs::create_directories(tmp / "unit");
  testing::write_text(tmp / "unit" / "unit.json", "{}");
  write_png(tmp / "unit" / "p.png", disc_picture(40, 40, Vec3(0, 1, 0), 0.5f, nullptr));
  const auto r = run_pelt("unit from-photos " + (tmp / "unit" / "p.png").string() +
                          " --angles 90 --key '#00ff00' -q -o " + (tmp / "unit").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "unit").string() +
                       ": holds p.png, an input of this run; refusing to replace the folder\n");
  EXPECT_TRUE(fs::exists(tmp / "unit" / "p.png"));
}

}  // namespace pelt
