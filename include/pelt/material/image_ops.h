#pragma once
// Image operations for material units: crops with transparent padding and alpha-aware resizing.
// Images follow pelt::Image (row 0 at the top, straight alpha in the last channel of 2- and
// 4-channel images).

#include <pelt/core/image.h>

namespace pelt {

// An integer pixel rectangle: columns [x, x + w), rows [y, y + h) (row 0 at the top).
struct CropRect {
  int x = 0, y = 0, w = 0, h = 0;
  bool operator==(const CropRect&) const = default;
};

// The `rect` part of `image`; pixels outside the image are 0 in every channel (transparent for
// images with alpha, black otherwise). Throws MemoryLimitError for an absurd rectangle.
Image crop_image(const Image& image, const CropRect& rect);

// `image` resized to `width` x `height`, each axis separately: an exact area average when the
// axis shrinks (every source pixel contributes by the length of its overlap, so the mean is
// kept), linear interpolation between pixel centres when it grows. Images with alpha (2 or 4
// channels) are resized premultiplied and divided back, so transparent pixels do not bleed
// their colour into the edges; the alpha channel comes out exactly as a 1-channel image of the
// alpha alone would.
Image resize_image(const Image& image, int width, int height);

}  // namespace pelt
