#pragma once
// Material units from photographs (paper §4.1): "the background of the image is set to be
// transparent ... If the images have colors, they are converted to gray-scaled images."
//
// For each photograph of the material (one per view direction):
//  1. alpha: from a matte given with it; else from the picture's own alpha channel
//     (key "alpha"); else by keying its backdrop: a key colour ("#rrggbb": alpha rises smoothly
//     with the sRGB distance from the key), or automatically ("auto"): the backdrop's colours are
//     learnt from a band along the picture's border (k-means clusters with their covariances;
//     clusters holding little of the border are taken for material touching the edge and
//     dropped), alpha rises smoothly with the Mahalanobis distance to the nearest backdrop
//     colour (soft edges), then specks off the material are removed and small enclosed holes
//     filled;
//  2. colour: where alpha is partial the keyed backdrop colour is unmixed,
//     fg = (c − (1 − α) bg) / α (not with a matte, whose backdrop is unknown);
//  3. gray: gray_from_rgb (core/image.h) of the linear colour;
//  4. crop: around the material (alpha > 2/255), centred horizontally on the root; the root is
//     given (fractions of the picture, x from the left, y from the top) or found as the bottom
//     of the material at the alpha-weighted centre of its lowest rows (the material is assumed
//     to stand on its root, strands up the picture); all crops are grown to the largest, so
//     every view has the same scale, and padded with transparency where they leave the picture;
//  5. resize: to `size` pixels high (area average, premultiplied), the width keeping the crop's
//     aspect.
// So with a matte, the unit's alpha is exactly resize(crop(matte)).

#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/material/image_ops.h>
#include <pelt/material/material_unit.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pelt {

struct PhotoView {
  std::filesystem::path image;
  std::filesystem::path matte;  // empty: key the picture
  float theta_deg = 90.0f;
  float phi_deg = 0.0f;  // anisotropic units only
};

struct PhotoUnitOptions {
  std::vector<PhotoView> photos;
  bool anisotropic = false;
  std::string key = "auto";  // "auto", "alpha" or "#rrggbb", for photos without a matte
  int size = 128;            // output height in pixels
  std::optional<Vec2> root;  // fractions of the picture; empty: found from the alpha
  std::string name = "photos";
};

// The unit, with each view's `source` and `crop` set. Throws UsageError for bad options and
// InputError naming the file for unreadable pictures or a matte of the wrong size.
MaterialUnit unit_from_photos(const PhotoUnitOptions& options);

// ---- the steps, for tests and other tools; images are linear RGB (3 channels) ----

// Alpha (1 channel) keyed against an sRGB-encoded key colour (components in [0, 1]): 0 within
// `tolerance` of it, 1 beyond tolerance + softness, smooth in between.
Image key_color(const Image& rgb, const Vec3& key_srgb, float tolerance = 0.12f, float softness = 0.18f);

struct BorderKey {
  Image alpha;                 // 1 channel
  std::vector<Vec3> backdrop;  // the backdrop colours kept (linear RGB)
  Image background;            // 3 channels: the backdrop colour nearest each pixel (linear RGB)
};
// Automatic keying from the picture's border (step 1 above).
BorderKey key_border(const Image& rgb);

// Colour with the backdrop `bg` (per pixel, 3 channels) unmixed where 0 < alpha < 1.
Image unmix_background(const Image& rgb, const Image& alpha, const Image& bg);

// Bounding box of the pixels with alpha > threshold (w = 0 when there are none).
CropRect alpha_bounds(const Image& alpha, float threshold = 2.0f / 255.0f);

// Intersection over union of the regions where a and b (1 channel, same size) exceed
// `threshold`.
double alpha_iou(const Image& a, const Image& b, float threshold = 0.5f);

// Parses "#rrggbb" (or "rrggbb") to sRGB components in [0, 1]; throws UsageError.
Vec3 parse_hex_color(const std::string& text);

}  // namespace pelt
