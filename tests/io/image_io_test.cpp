#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace fs = std::filesystem;

namespace pelt {

namespace {
Image gradient(int w, int h, int c) {
  Image img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = float((x * 7 + y * 13 + k * 29) % 256) / 255.0f;
  return img;
}
}  // namespace

TEST(ImageIo, PngRoundTripWithinOneCode) {
  testing::TempDir tmp;
  const Image img = gradient(17, 9, 4);
  write_png(tmp / "a.png", img);
  const Image back = read_image(tmp / "a.png");
  ASSERT_EQ(back.width(), 17);
  ASSERT_EQ(back.height(), 9);
  ASSERT_EQ(back.channels(), 4);
  for (size_t i = 0; i < img.data().size(); ++i) {
    const bool alpha = i % 4 == 3;
    // Colour goes through 8-bit sRGB: compare in sRGB codes; alpha is linear 8-bit.
    const float a = alpha ? img.data()[i] : linear_to_srgb(img.data()[i]);
    const float b = alpha ? back.data()[i] : linear_to_srgb(back.data()[i]);
    ASSERT_NEAR(a, b, 0.5f / 255.0f + 1e-6f) << i;
  }
}

TEST(ImageIo, ExrRoundTripIsExact) {
  testing::TempDir tmp;
  Image img = gradient(8, 5, 4);
  img.at(3, 2, 0) = 12.5f;  // HDR values survive
  write_exr(tmp / "a.exr", img);
  const Image back = read_image(tmp / "a.exr");
  ASSERT_EQ(back.channels(), 4);
  EXPECT_EQ(back.data(), img.data());
}

TEST(ImageIo, GrayExpandsToRgbInExr) {
  testing::TempDir tmp;
  write_exr(tmp / "g.exr", gradient(3, 3, 1));
  const Image back = read_image(tmp / "g.exr");
  EXPECT_EQ(back.channels(), 4);
}

TEST(ImageIo, BadFilesGiveClearErrors) {
  testing::TempDir tmp;
  testing::write_text(tmp / "bad.png", "\x89PNG\r\n\x1a\n garbage");
  testing::write_text(tmp / "empty.png", "");
  testing::write_text(tmp / "bad.exr", std::string("\x76\x2f\x31\x01", 4) + "xxxx");
  fs::create_directories(tmp / "dir.png");
  auto msg = [&](const fs::path& p) {
    try {
      read_image(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg(tmp / "bad.png").find("not a readable PNG/JPEG image"), std::string::npos);
  EXPECT_NE(msg(tmp / "empty.png").find("file is empty"), std::string::npos);
  EXPECT_NE(msg(tmp / "bad.exr").find("not a readable EXR image"), std::string::npos);
  EXPECT_NE(msg(tmp / "dir.png").find("is a folder"), std::string::npos);
  EXPECT_NE(msg(tmp / "missing.png").find("no such file"), std::string::npos);
  EXPECT_EQ(msg(tmp / "missing.png").rfind((tmp / "missing.png").string(), 0), 0u);  // names the file first
}

TEST(ImageIo, WritesAtomicallyAndRefusesInputs) {
  testing::TempDir tmp;
  write_png(tmp / "in.png", gradient(4, 4, 3));
  read_image(tmp / "in.png");  // now an input
  EXPECT_THROW(write_png(tmp / "in.png", gradient(4, 4, 3)), InputError);
  EXPECT_THROW(write_png(tmp / "nodir" / "x.png", gradient(4, 4, 3)), InputError);
  EXPECT_THROW(write_image(tmp / "x.bmp", gradient(4, 4, 3)), InputError);
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(ImageIo, ReadsJpegAndDataPng) {
  // tests/data/gradient.jpg: 16x8, red at the top to blue at the bottom (ImageMagick gradient).
  const Image jpg = read_image(testing::test_data_dir() / "gradient.jpg");
  ASSERT_EQ(jpg.width(), 16);
  ASSERT_EQ(jpg.height(), 8);
  ASSERT_EQ(jpg.channels(), 3);
  EXPECT_GT(jpg.at(0, 0, 0), 0.7f);
  EXPECT_LT(jpg.at(0, 0, 2), 0.1f);
  EXPECT_GT(jpg.at(0, 7, 2), 0.7f);
  // An 8-bit gray matte is read as data, without the sRGB curve.
  const Image matte = read_image_data(testing::data_dir() / "photos/lemur_alpha.png");
  EXPECT_EQ(matte.width(), 680);
  EXPECT_EQ(matte.height(), 440);
  EXPECT_EQ(matte.channels(), 1);
}

}  // namespace pelt
