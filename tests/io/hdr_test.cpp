#include <pelt/core/error.h>
#include <pelt/io/hdr.h>
#include <pelt/io/image_io.h>

#include <gtest/gtest.h>

#include <cmath>

#include "input_error.h"
#include "testing.h"

namespace pelt {
namespace {

std::string error_of(const std::string& bytes) {
  return testing::input_error([&] { parse_hdr(bytes, "e.hdr"); });
}

// An HDR-range image: values over 16 stops, runs of equal pixels and noise-like rows.
Image hdr_pattern(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const bool flat = y % 3 == 0 && x < w / 2;  // long runs for the run-length coder
        img.at(x, y, c) =
            flat ? 0.25f : std::ldexp(0.3f + 0.05f * float((x * 7 + c * 3) % 11), (x + y) % 16 - 8);
      }
  return img;
}

}  // namespace

TEST(Hdr, RoundTripWithinTheRgbePrecision) {
  for (int w : {3, 8, 64, 130}) {  // flat lines below 8 pixels, run-length ones from 8
    const Image img = hdr_pattern(w, 5);
    const Image back = parse_hdr(encode_hdr(img), "rt.hdr");
    ASSERT_EQ(back.width(), w);
    ASSERT_EQ(back.height(), 5);
    ASSERT_EQ(back.channels(), 3);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < w; ++x) {
        const float* a = img.pixel(x, y);
        const float m = std::max({a[0], a[1], a[2]});
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(back.at(x, y, c), a[c], m / 128.0f)
              << "w " << w << " at " << x << "," << y << " c " << c;
      }
  }
}

TEST(Hdr, ReadImageReadsHdrFilesAndBlackStaysBlack) {
  testing::TempDir tmp;
  Image img(9, 2, 3, 0.0f);
  img.at(4, 1, 0) = 1000.0f, img.at(4, 1, 1) = 1.0f;
  img.at(5, 0, 2) = -3.0f;  // negative: written as 0
  write_hdr(tmp / "a.hdr", img);
  const Image back = read_image(tmp / "a.hdr");
  ASSERT_EQ(back.width(), 9);
  EXPECT_EQ(back.at(0, 0, 0), 0.0f);
  EXPECT_EQ(back.at(5, 0, 2), 0.0f);
  EXPECT_NEAR(back.at(4, 1, 0), 1000.0f, 1000.0f / 128);
  EXPECT_NEAR(back.at(4, 1, 1), 1.0f, 1000.0f / 128);
}

TEST(Hdr, DecodesTheOldRepeatCodeAndCrLfHeaders) {
  const std::string px = std::string("\x80\x40\x20\x81", 4) + std::string("\x01\x01\x01\x02", 4);
  const Image img = parse_hdr("#?RGBE\r\nGAMMA=1\r\n\r\n-Y 1 +X 3\r\n" + px, "old.hdr");
  ASSERT_EQ(img.width(), 3);
  for (int x = 0; x < 3; ++x) {
    EXPECT_FLOAT_EQ(img.at(x, 0, 0), 128.5f / 128.0f);
    EXPECT_FLOAT_EQ(img.at(x, 0, 2), 32.5f / 128.0f);
  }
}

TEST(Hdr, MalformedFilesAreRefusedWithTheirReason) {
  const std::string head = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n";
  EXPECT_EQ(error_of(""), "e.hdr: file is empty");
  EXPECT_EQ(error_of("#?JPEG\n\n-Y 1 +X 1\n"),
            "e.hdr: not a Radiance HDR file (it does not start with #?RADIANCE or #?RGBE)");
  EXPECT_EQ(error_of("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"),
            "e.hdr: HDR header ends before its blank line and resolution");
  EXPECT_EQ(error_of(head), "e.hdr: HDR header ends before the resolution line");
  EXPECT_EQ(error_of(head + "-Y 2 -X 2\n"),
            "e.hdr: HDR resolution line '-Y 2 -X 2' is not supported (expected '-Y height +X width')");
  EXPECT_EQ(error_of(head + "-Y 0 +X 2\n"), "e.hdr: HDR image has no pixels (-Y 0 +X 2)");
  EXPECT_EQ(error_of(head + "-Y 3 +X 1\n" + std::string("\x80\x80\x80\x81", 4)),
            "e.hdr: HDR pixel data ends before scanline 1 of 3 (truncated)");
  EXPECT_EQ(error_of(head + "-Y 2 +X 3\n" + std::string("\x80\x80\x80\x81", 4) + std::string(5, '\x10')),
            "e.hdr: HDR pixel data ends in scanline 0 of 2 (truncated)");
  EXPECT_EQ(error_of(head + "-Y 1 +X 8\n" + std::string("\x02\x02\x00\x09", 4) + std::string(40, '\x01')),
            "e.hdr: HDR scanline 0 says it is 9 pixels wide, the image is 8");
  EXPECT_EQ(error_of(head + "-Y 1 +X 8\n" + std::string("\x02\x02\x00\x08\x00", 5) + std::string(40, '\x01')),
            "e.hdr: HDR scanline 0: a run of length 0");
  EXPECT_EQ(error_of(head + "-Y 1 +X 2\n" + std::string("\x01\x01\x01\x01\x01\x01\x01\x01", 8)),
            "e.hdr: HDR scanline 0: a repeat code with no pixel before it");
}

}  // namespace pelt
