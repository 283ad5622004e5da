// The contact sheet's text (stb_easy_font glyphs rasterized by draw_text) and its layout.
#include <pelt/material/contact_sheet.h>

#include <gtest/gtest.h>

#include <string>

namespace pelt {
namespace {

struct Ink {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // bounding box, inclusive
  int pixels = 0;
};

Ink ink_of(const Image& img) {
  Ink k;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      if (img.at(x, y, 0) <= 0.5f) continue;
      ++k.pixels;
      k.x0 = std::min(k.x0, x), k.y0 = std::min(k.y0, y), k.x1 = std::max(k.x1, x), k.y1 = std::max(k.y1, y);
    }
  }
  return k;
}

Image drawn(const std::string& text, int scale = 1, int x = 4, int y = 4) {
  Image img(120, 40, 3, 0.0f);
  draw_text(img, x, y, text, Vec3(1.0f), scale);
  return img;
}

TEST(ContactSheetText, InkStartsAtTheCornerAndSpansTheMeasuredWidth) {
  for (const std::string text : {"fur", "carpet 30/60", "90", "Towel", "0.5-1_2:3"}) {
    const Ink k = ink_of(drawn(text));
    ASSERT_GT(k.pixels, 0) << text;
    EXPECT_EQ(k.x0, 4) << text;
    EXPECT_EQ(k.x1 + 1 - 4, text_width(text)) << text;
    EXPECT_GE(k.y0, 4) << text;
    EXPECT_LE(k.y1 - 4, 11) << text;  // glyphs (descenders too) fit the sheet's 12-pixel label line
  }
  EXPECT_EQ(text_width(""), 0);
  EXPECT_EQ(text_width(" "), 0);
}

TEST(ContactSheetText, ScaleMultipliesEverything) {
  const Ink a = ink_of(drawn("30/60")), b = ink_of(drawn("30/60", 2));
  EXPECT_EQ(b.pixels, 4 * a.pixels);
  EXPECT_EQ(text_width("30/60", 2), 2 * text_width("30/60"));
  EXPECT_EQ(b.x1 - b.x0 + 1, 2 * (a.x1 - a.x0 + 1));
  EXPECT_EQ(b.y1 - b.y0 + 1, 2 * (a.y1 - a.y0 + 1));
}

TEST(ContactSheetText, DistinctTextsDrawDistinctPictures) {
  // Every printable ASCII character has its own glyph, lower case included (the old 5x7 font
  // drew lower case as upper case and the rest as a box), except the one pair stb_easy_font draws
  // with the same strokes: 'l' and '|'.
  std::string printable, alike;
  for (char c = '!'; c < 127; ++c) printable.push_back(c);
  for (size_t i = 0; i < printable.size(); ++i) {
    const Image a = drawn(std::string(1, printable[i]));
    EXPECT_GT(ink_of(a).pixels, 0) << printable[i];
    for (size_t j = 0; j < i; ++j) {
      const Image b = drawn(std::string(1, printable[j]));
      bool same = true;
      for (int y = 0; y < a.height() && same; ++y)
        for (int x = 0; x < a.width() && same; ++x) same = a.at(x, y, 0) == b.at(x, y, 0);
      if (same) alike += std::string(1, printable[j]) + printable[i] + " ";
    }
  }
  EXPECT_EQ(alike, "l| ");
}

TEST(ContactSheetText, DegreeSignAndOtherBytes) {
  // "°" is a small ring at the top of the line, after the digits.
  const Ink digits = ink_of(drawn("45")), with = ink_of(drawn("45\xC2\xB0"));
  EXPECT_EQ(with.pixels, digits.pixels + 8);
  // After the digits' trailing gap (one or two pixels: stb_easy_font's advance), the 3-pixel ring.
  EXPECT_GE(with.x1, digits.x1 + 1 + 3);
  EXPECT_LE(with.x1, digits.x1 + 2 + 3);
  EXPECT_EQ(text_width("45\xC2\xB0"), with.x1 + 1 - 4);
  // Control and non-ASCII bytes draw as '?', never read outside the font's tables.
  const Ink q = ink_of(drawn("?"));
  for (const std::string odd : {"\x01", "\x7f", "\xff", "\xC2", "\xC3\xA9"}) {
    const Ink k = ink_of(drawn(odd));
    EXPECT_EQ(k.pixels, q.pixels * int(odd.size())) << int(uint8_t(odd[0]));
  }
}

TEST(ContactSheetText, ClipsAtTheImageEdges) {
  Image img(10, 6, 1, 0.0f);
  draw_text(img, -7, -3, "WWW long text that runs off", Vec3(1.0f), 3);
  draw_text(img, 8, 4, "x", Vec3(1.0f), 2);
  EXPECT_GT(ink_of(img).pixels, 0);
}

}  // namespace
}  // namespace pelt
