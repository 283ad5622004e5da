#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/strands/tfx.h>

#include <gtest/gtest.h>

#include "input_error.h"
#include "testing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace pelt;
namespace pt = pelt::testing;

namespace {

void put_u32(std::string& s, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + size_t(i)] = char((v >> (8 * i)) & 0xff);
}
void put_f32(std::string& s, size_t at, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(s, at, v);
}

// A .tfx with `strands` strands of `per` points: strand i runs from (i, 0, 0) up along y.
std::string make_tfx(uint32_t strands, uint32_t per, float version = 3.0f) {
  std::string s(kTfxHeaderBytes + size_t(strands) * per * 12, '\0');
  put_f32(s, 0, version);
  put_u32(s, 4, strands);
  put_u32(s, 8, per);
  put_u32(s, 144, uint32_t(kTfxHeaderBytes));
  for (uint32_t i = 0; i < strands; ++i) {
    for (uint32_t k = 0; k < per; ++k) {
      const size_t at = kTfxHeaderBytes + (size_t(i) * per + k) * 12;
      put_f32(s, at, float(i));
      put_f32(s, at + 4, float(k));
      put_f32(s, at + 8, 0.5f);
    }
  }
  return s;
}

std::string message(const std::string& bytes) {
  return pt::input_error([&] { parse_tfx(bytes, "t.tfx"); }, "(no error)");
}

}  // namespace

TEST(Tfx, ParsesPolylines) {
  const StrandSet s = parse_tfx(make_tfx(3, 4), "t.tfx");
  EXPECT_FLOAT_EQ(s.version, 3.0f);
  ASSERT_EQ(s.strand_count(), 3u);
  EXPECT_EQ(s.points_per_strand, 4u);
  EXPECT_EQ(s.points.size(), 12u);
  EXPECT_EQ(s.strand(2)[3], Vec3(2, 3, 0.5f));
  EXPECT_DOUBLE_EQ(s.strand_length(1), 3.0);
  EXPECT_EQ(s.min, Vec3(0, 0, 0.5f));
  EXPECT_EQ(s.max, Vec3(2, 3, 0.5f));
  EXPECT_EQ(s.zero_length, 0u);
}

TEST(Tfx, CountsZeroLengthStrands) {
  std::string b = make_tfx(3, 4);
  for (uint32_t k = 0; k < 4; ++k) {  // strand 1: every point at (7, 7, 7)
    const size_t at = kTfxHeaderBytes + (4 + k) * 12;
    put_f32(b, at, 7), put_f32(b, at + 4, 7), put_f32(b, at + 8, 7);
  }
  const StrandSet s = parse_tfx(b, "t.tfx");
  EXPECT_EQ(s.zero_length, 1u);
  EXPECT_EQ(s.strand_length(1), 0.0);
}

TEST(Tfx, RefusesMalformedFiles) {
  EXPECT_EQ(message(""), "t.tfx: truncated: 0 bytes, shorter than the 148-byte TressFX header");
  EXPECT_EQ(message(make_tfx(2, 4).substr(0, 100)),
            "t.tfx: truncated: 100 bytes, shorter than the 148-byte TressFX header");
  EXPECT_EQ(message(make_tfx(2, 4, 1.0f)),
            "t.tfx: not a TressFX file (version field reads 1, expected 2.x to 4.x)");
  EXPECT_EQ(message(make_tfx(2, 4, std::numeric_limits<float>::quiet_NaN())),
            "t.tfx: not a TressFX file (version field reads nan, expected 2.x to 4.x)");
  EXPECT_EQ(message(make_tfx(0, 4)), "t.tfx: the header says the file holds no strands");
  EXPECT_EQ(message(make_tfx(2, 1)), "t.tfx: absurd point count per strand 1 (expected 2 to 4096)");

  std::string b = make_tfx(2, 4);
  EXPECT_EQ(
      message(b.substr(0, b.size() - 1)),
      "t.tfx: 2 strands x 4 points need 96 bytes from offset 148 but the file holds only 95 (truncated, "
      "or the counts are wrong)");
  put_u32(b, 4, 4000000000u);  // 4e9 strands in a 244-byte file: refused before allocating
  EXPECT_EQ(message(b),
            "t.tfx: 4000000000 strands x 4 points need 192000000000 bytes from offset 148 but the file holds "
            "only 96 (truncated, or the counts are wrong)");

  b = make_tfx(2, 4);
  put_u32(b, 144, 1u << 30);
  EXPECT_EQ(message(b),
            "t.tfx: the point positions' offset 1073741824 lies outside the file's data (148 to 244 bytes)");
  put_u32(b, 144, 16);
  EXPECT_EQ(message(b),
            "t.tfx: the point positions' offset 16 lies outside the file's data (148 to 244 bytes)");

  b = make_tfx(2, 4) + std::string(12, '\0');
  EXPECT_EQ(message(b),
            "t.tfx: 12 unexpected bytes after the point positions (do the header's counts match the data?)");
  put_u32(b, 12, 500);  // another section's offset: trailing data is that section
  EXPECT_EQ(message(b), "(no error)");

  b = make_tfx(2, 4);
  put_f32(b, kTfxHeaderBytes + (4 + 2) * 12 + 4, std::numeric_limits<float>::infinity());
  EXPECT_EQ(message(b), "t.tfx: strand 1, point 2 has a NaN or infinite coordinate");
}

TEST(Tfx, RefusesWhatExceedsTheMemoryCeiling) {
  const size_t saved = memory_ceiling();
  set_memory_ceiling(1000);
  EXPECT_THROW(parse_tfx(make_tfx(100, 4), "t.tfx"), MemoryLimitError);
  set_memory_ceiling(saved);
}

TEST(Tfx, ReadsTheBundledBear) {
  const StrandSet s = load_tfx(pt::data_dir() / "strands/bear.tfx");
  EXPECT_EQ(s.strand_count(), 48113u);
  EXPECT_EQ(s.points_per_strand, 4u);
  // Its shortest strands are about 1e-4 long in an extent of about 200: a few float steps of the
  // coordinates, zero length as far as the data can tell (ATTRIBUTION.md: "some strands have zero
  // length"), but no two points are exactly equal.
  EXPECT_GT(s.zero_length, 0u);
  EXPECT_LT(s.zero_length, 100u);
  double shortest = 1e30;
  for (size_t i = 0; i < s.strand_count(); ++i) shortest = std::min(shortest, s.strand_length(i));
  EXPECT_GT(shortest, 0.0);
  EXPECT_LT(shortest, 1e-3);
  EXPECT_LT(s.min.x, s.max.x);
}

TEST(Tfx, StrandsInfoCommand) {
  const auto r = pt::run_pelt("strands info '" + (pt::data_dir() / "strands/bear.tfx").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("count:       48113 strands"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("points:      4 per strand, 192452 in all"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zero-length:"), std::string::npos) << r.out;

  pt::TempDir tmp;
  pt::write_text(tmp / "short.tfx", make_tfx(2, 4).substr(0, 200));
  const auto bad = pt::run_pelt("strands info '" + (tmp / "short.tfx").string() + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(
      bad.err.find("pelt: error: " + (tmp / "short.tfx").string() + ": 2 strands x 4 points need 96 bytes"),
      std::string::npos)
      << bad.err;
}
