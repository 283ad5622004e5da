#include <pelt/material/contact_sheet.h>

#include <pelt/core/error.h>
#include <pelt/material/image_ops.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

// stb_easy_font is a header of static functions; not every one of them is used here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace pelt {

namespace {

// Printable ASCII comes from stb_easy_font (it builds each glyph from 1-pixel-thick quads on an
// integer grid); "°" (UTF-8 0xC2 0xB0), which that ASCII-only font lacks, is a 3 x 3 ring drawn
// here; any other byte is drawn as '?'.
struct Quad {
  int x0, y0, x1, y1;  // font pixels, [x0, x1) x [y0, y1), from the text's top-left corner
};

// The quads stb_easy_font emits for a run of printable ASCII starting at pen position x.
void ascii_quads(std::string run, int x, std::vector<Quad>& out) {
  int segments = 0;
  for (char c : run) {
    const int i = c - 32;
    segments += stb_easy_font_charinfo[i + 1].h_seg - stb_easy_font_charinfo[i].h_seg +
                stb_easy_font_charinfo[i + 1].v_seg - stb_easy_font_charinfo[i].v_seg;
  }
  struct Vertex {
    float x, y, z;
    unsigned char rgba[4];
  };
  static_assert(sizeof(Vertex) == 16, "stb_easy_font's vertex layout");
  std::vector<Vertex> v(4 * size_t(segments) + 4);  // room for every segment: none is dropped
  const int n =
      stb_easy_font_print(float(x), 0.0f, run.data(), nullptr, v.data(), int(v.size() * sizeof(Vertex)));
  for (int q = 0; q < n; ++q) {
    const Vertex& a = v[size_t(4 * q)];  // corners in the order (x0,y0) (x1,y0) (x1,y1) (x0,y1)
    const Vertex& c = v[size_t(4 * q + 2)];
    out.push_back(
        {int(std::lround(a.x)), int(std::lround(a.y)), int(std::lround(c.x)), int(std::lround(c.y))});
  }
}

// Lays `text` out: its quads and the pen position after the last glyph.
std::vector<Quad> layout(const std::string& text, int* advance = nullptr) {
  std::vector<Quad> quads;
  std::string run;
  int pen = 0;
  auto flush = [&] {
    if (run.empty()) return;
    ascii_quads(run, pen, quads);
    pen += stb_easy_font_width(run.data());
    run.clear();
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = uint8_t(text[i]);
    if (c == 0xC2 && i + 1 < text.size() && uint8_t(text[i + 1]) == 0xB0) {
      flush();
      for (const Quad& q : {Quad{0, 0, 3, 1}, Quad{0, 2, 3, 3}, Quad{0, 1, 1, 2}, Quad{2, 1, 3, 2}})
        quads.push_back({q.x0 + pen, q.y0, q.x1 + pen, q.y1});
      pen += 4;
      ++i;
    } else {
      run.push_back(c >= 32 && c < 127 ? char(c) : '?');
    }
  }
  flush();
  if (advance) *advance = pen;
  return quads;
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
  int right = 0;  // the ink's right edge (the pen's advance adds a gap after the last glyph)
  for (const Quad& q : layout(text)) right = std::max(right, q.x1);
  return right * scale;
}

void draw_text(Image& image, int x, int y, const std::string& text, const Vec3& color, int scale) {
  for (const Quad& q : layout(text))
    for (int j = q.y0 * scale; j < q.y1 * scale; ++j)
      for (int i = q.x0 * scale; i < q.x1 * scale; ++i) put(image, x + i, y + j, color);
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
