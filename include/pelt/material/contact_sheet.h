#pragma once
// A contact sheet of material units: one row per unit (wrapped after `columns` views), each view
// composited over a checkerboard (so the alpha shows), scaled to a common height, its root
// marked with a small red cross, labelled with its angles in degrees (θ, or θ/φ), and the row
// labelled with the unit's name.

#include <pelt/core/image.h>
#include <pelt/material/material_unit.h>

#include <vector>

namespace pelt {

struct ContactSheetOptions {
  int cell_height = 128;  // pixels per view image
  int columns = 10;       // views per line before a row wraps
  bool mark_roots = true;
};

// Linear RGB, 3 channels.
Image make_contact_sheet(const std::vector<const MaterialUnit*>& units,
                         const ContactSheetOptions& options = {});

// Draws `text` with its top-left corner at (x, y), `scale` pixels per font pixel, in `color` (RGB;
// for 1- or 2-channel images its first component): printable ASCII in stb_easy_font's glyphs
// (about 7 font pixels high, 12 with descenders and line gap; proportional), "°" as a small ring,
// any other byte as '?'. Pixels outside the image are clipped.
void draw_text(Image& image, int x, int y, const std::string& text, const Vec3& color, int scale = 1);
// Width in pixels of the ink of `text` drawn at `scale` (0 for no ink).
int text_width(const std::string& text, int scale = 1);

}  // namespace pelt
