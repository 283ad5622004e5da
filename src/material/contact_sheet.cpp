#include <pelt/material/contact_sheet.h>

#include <pelt/core/error.h>
#include <pelt/material/image_ops.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pelt {

namespace {

// 5x7 glyphs, one string per glyph, row after row ('#' = ink).
struct Glyph {
  char c;
  const char* rows;
};
constexpr Glyph kGlyphs[] = {
    {'A', ".###.#...##...#######...##...##...#"}, {'B', "####.#...##...#####.#...##...#####."},
    {'C', ".###.#...##....#....#....#...#.###."}, {'D', "####.#...##...##...##...##...#####."},
    {'E', "######....#....####.#....#....#####"}, {'F', "######....#....####.#....#....#...."},
    {'G', ".###.#...##....#.####...##...#.###."}, {'H', "#...##...##...#######...##...##...#"},
    {'I', ".###...#....#....#....#....#...###."}, {'J', "..###...#....#....#....#.#..#..##.."},
    {'K', "#...##..#.#.#..##...#.#..#..#.#...#"}, {'L', "#....#....#....#....#....#....#####"},
    {'M', "#...###.###.#.##.#.##...##...##...#"}, {'N', "#...##...###..##.#.##..###...##...#"},
    {'O', ".###.#...##...##...##...##...#.###."}, {'P', "####.#...##...#####.#....#....#...."},
    {'Q', ".###.#...##...##...##.#.##..#..##.#"}, {'R', "####.#...##...#####.#.#..#..#.#...#"},
    {'S', ".#####....#.....###.....#....#####."}, {'T', "#####..#....#....#....#....#....#.."},
    {'U', "#...##...##...##...##...##...#.###."}, {'V', "#...##...##...##...##...#.#.#...#.."},
    {'W', "#...##...##...##.#.##.#.##.#.#.#.#."}, {'X', "#...##...#.#.#...#...#.#.#...##...#"},
    {'Y', "#...##...#.#.#...#....#....#....#.."}, {'Z', "#####....#...#...#...#...#....#####"},
    {'0', ".###.#...##..###.#.###..##...#.###."}, {'1', "..#...##....#....#....#....#...###."},
    {'2', ".###.#...#....#...#...#...#...#####"}, {'3', "####.....#....#.###.....#....#####."},
    {'4', "...#...##..#.#.#..#.#####...#....#."}, {'5', "######....####.....#....##...#.###."},
    {'6', "..##..#...#....####.#...##...#.###."}, {'7', "#####....#...#...#...#....#....#..."},
    {'8', ".###.#...##...#.###.#...##...#.###."}, {'9', ".###.#...##...#.####....#...#..##.."},
    {'.', "..........................##...##.."}, {'-', "...............#####..............."},
    {'/', ".........#...#...#...#...#........."}, {':', "......##...##........##...##......."},
    {'_', "..............................#####"}, {' ', "..................................."},
};
constexpr const char* kBox = "######...##...##...##...##...######";
constexpr const char* kDegree = ".##..#..#..##......................";

const char* glyph(unsigned char c) {
  if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
  for (const Glyph& g : kGlyphs)
    if (g.c == char(c)) return g.rows;
  return kBox;
}

// Decodes UTF-8 "°" (0xC2 0xB0) as one glyph; other bytes one by one.
template <class F>
void for_each_glyph(const std::string& text, F&& fn) {
  for (size_t i = 0; i < text.size(); ++i) {
    if (uint8_t(text[i]) == 0xC2 && i + 1 < text.size() && uint8_t(text[i + 1]) == 0xB0) {
      fn(kDegree);
      ++i;
    } else {
      fn(glyph(uint8_t(text[i])));
    }
  }
}

void put(Image& img, int x, int y, const Vec3& c) {
  if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) return;
  float* p = img.pixel(x, y);
  const int n = img.channels() >= 3 ? 3 : 1;
  for (int k = 0; k < n; ++k) p[k] = c[k];
  if (img.channels() == 2 || img.channels() == 4) p[img.channels() - 1] = 1.0f;
}

std::string angle_label(float rad) {
  char buf[16];
  const float d = degrees(rad);
  if (std::abs(d - std::round(d)) < 0.05f)
    std::snprintf(buf, sizeof buf, "%d", int(std::lround(d)));
  else
    std::snprintf(buf, sizeof buf, "%.1f", d);
  return buf;
}

}  // namespace

int text_width(const std::string& text, int scale) {
  int n = 0;
  for_each_glyph(text, [&](const char*) { ++n; });
  return n > 0 ? (6 * n - 1) * scale : 0;
}

void draw_text(Image& image, int x, int y, const std::string& text, const Vec3& color, int scale) {
  int cx = x;
  for_each_glyph(text, [&](const char* rows) {
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 5; ++c)
        if (rows[r * 5 + c] == '#')
          for (int j = 0; j < scale; ++j)
            for (int i = 0; i < scale; ++i) put(image, cx + c * scale + i, y + r * scale + j, color);
    cx += 6 * scale;
  });
}

Image make_contact_sheet(const std::vector<const MaterialUnit*>& units, const ContactSheetOptions& opt) {
  PELT_CHECK(!units.empty() && opt.cell_height >= 8 && opt.columns >= 1);
  const int pad = 8, label_h = 12, name_scale = 2;
  const int H = opt.cell_height;
  int name_w = 0;
  for (const MaterialUnit* u : units) name_w = std::max(name_w, text_width(u->name, name_scale));
  name_w += 2 * pad;
  // Cell images, scaled to the common height.
  struct Cell {
    Image img;
    std::string label;
    Vec2 root;
    int width;
  };
  std::vector<std::vector<Cell>> rows;
  int sheet_w = 0, sheet_h = pad;
  std::vector<int> line_counts;
  for (const MaterialUnit* u : units) {
    std::vector<Cell> cells;
    for (const UnitView& v : u->views) {
      Cell c;
      const int w =
          std::max(1, int(std::lround(float(H) * float(v.image.width()) / float(v.image.height()))));
      c.img = resize_image(v.image, w, H);
      c.label = angle_label(v.theta);
      if (u->kind == UnitKind::Anisotropic) c.label.append("/").append(angle_label(v.phi));
      c.root = v.root;
      c.width = std::max(w, text_width(c.label));
      cells.push_back(std::move(c));
    }
    int lines = 0;
    for (size_t b = 0; b < cells.size(); b += size_t(opt.columns)) {
      int x = name_w;
      for (size_t i = b; i < std::min(cells.size(), b + size_t(opt.columns)); ++i) x += cells[i].width + pad;
      sheet_w = std::max(sheet_w, x);
      ++lines;
    }
    sheet_h += lines * (H + label_h + pad) + pad;
    line_counts.push_back(lines);
    rows.push_back(std::move(cells));
  }
  Image sheet(sheet_w, sheet_h, 3, 0.02f);
  int y = pad;
  const Vec3 ink(0.85f), root_ink(0.9f, 0.05f, 0.03f);
  for (size_t r = 0; r < rows.size(); ++r) {
    draw_text(sheet, pad, y + H / 2 - 7, units[r]->name, ink, name_scale);
    const std::vector<Cell>& cells = rows[r];
    for (size_t b = 0; b < cells.size(); b += size_t(opt.columns)) {
      int x = name_w;
      for (size_t i = b; i < std::min(cells.size(), b + size_t(opt.columns)); ++i) {
        const Cell& c = cells[i];
        const int ox = x + (c.width - c.img.width()) / 2;
        for (int j = 0; j < H; ++j) {
          for (int k = 0; k < c.img.width(); ++k) {
            const float check = ((k / 8 + j / 8) % 2) ? 0.10f : 0.16f;
            const float a = c.img.at(k, j, 1);
            const float g = c.img.at(k, j, 0) * a + check * (1.0f - a);
            float* p = sheet.pixel(ox + k, y + j);
            p[0] = p[1] = p[2] = g;
          }
        }
        if (opt.mark_roots) {
          const int rx = ox + int(std::lround(c.root.x * float(c.img.width() - 1)));
          const int ry = y + int(std::lround((1.0f - c.root.y) * float(H - 1)));
          for (int d = -3; d <= 3; ++d) put(sheet, rx + d, ry, root_ink), put(sheet, rx, ry + d, root_ink);
        }
        draw_text(sheet, x + (c.width - text_width(c.label)) / 2, y + H + 3, c.label, ink);
        x += c.width + pad;
      }
      y += H + label_h + pad;
    }
    y += pad;
  }
  return sheet;
}

}  // namespace pelt
