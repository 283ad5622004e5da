// Message pieces (core/text.h): bytes from files shown safely, compact numbers, the nearest name.
#include <pelt/core/text.h>

#include <gtest/gtest.h>

#include <string>

namespace pelt {

TEST(Text, PrintableEscapesWhatIsNotText) {
  EXPECT_EQ(printable("plain text 123"), "plain text 123");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("tab\tcr\rlf\n"), "tab\\tcr\\rlf\\n");
  EXPECT_EQ(printable("\x1b[31m"), "\\x1b[31m");       // no terminal escape gets through
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 stays
  EXPECT_EQ(printable("\xc3"), "\\xc3");               // a cut sequence does not
  EXPECT_EQ(printable("\xff\xfe\x80"), "\\xff\\xfe\\x80");
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");  // overlong
  EXPECT_EQ(printable("\xc2\x9b"), "\\xc2\\x9b");  // C1 control (CSI)
}

TEST(Text, QuoteBytesCutsAndQuotes) {
  EXPECT_EQ(quote_bytes("ply"), "'ply'");
  EXPECT_EQ(quote_bytes(std::string(100, 'x'), 10), "'xxxxxxxxxx...'");
  EXPECT_EQ(quote_bytes("\x01\x02", 40), "'\\x01\\x02'");
  // Never cut inside a UTF-8 sequence.
  EXPECT_EQ(quote_bytes("ab\xc3\xa9z", 3), "'ab...'");
  // Random bytes: only printable ASCII comes out.
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += char(i);
  for (char c : quote_bytes(bytes, 256)) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
  }
}

TEST(Text, CompactNumber) {
  EXPECT_EQ(compact_number(0), "0");
  EXPECT_EQ(compact_number(-0.0), "0");
  EXPECT_EQ(compact_number(42), "42");
  EXPECT_EQ(compact_number(-7), "-7");
  EXPECT_EQ(compact_number(95), "95");
  EXPECT_EQ(compact_number(0.5), "0.5");
  EXPECT_EQ(compact_number(123456789012345.0), "123456789012345");
  EXPECT_EQ(compact_number(1e300), "1e+300");
  EXPECT_EQ(compact_number(-3.4028235e38), "-3.40282e+38");
  EXPECT_EQ(compact_number(1.0 / 3.0), "0.333333");
  EXPECT_EQ(compact_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(compact_number(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_LE(compact_number(-1.7976931348623157e308).size(), 14u);
}

TEST(Text, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("fov", "fov_deg"), 4u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("cuont", "count"), 1u);  // a transposition is one edit
}

TEST(Text, NearestName) {
  const std::vector<std::string> keys{"count", "method", "seed"};
  EXPECT_EQ(nearest_name("cuont", keys), "count");
  EXPECT_EQ(nearest_name("metod", keys), "method");
  EXPECT_EQ(nearest_name("SEED", keys), "seed");
  EXPECT_EQ(nearest_name("exposure", keys), "");  // nothing near
  EXPECT_EQ(nearest_name("seed", keys), "");      // not a misspelling
  EXPECT_EQ(nearest_name("fov", {"eye", "fov_deg", "up"}), "fov_deg");
  EXPECT_EQ(nearest_name("up", {"eye", "fov_deg", "upper"}), "");  // too short to be a prefix
  EXPECT_EQ(did_you_mean("sed", keys), " (did you mean 'seed'?)");
  EXPECT_EQ(did_you_mean("zzzzzz", keys), "");
}

}  // namespace pelt
