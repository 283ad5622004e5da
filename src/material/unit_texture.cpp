#include <pelt/material/unit_texture.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/material/image_ops.h>

namespace pelt {

UnitTexture::UnitTexture(const std::vector<const Image*>& images) {
  size_t total = 0;
  for (const Image* img : images) {
    PELT_CHECK(img && img->channels() == 2 && !img->empty()) << "unit images are gray + alpha";
    int w = img->width(), h = img->height();
    for (;;) {
      total += size_t(w) * size_t(h) * 2;
      if (w == 1 && h == 1) break;
      w = std::max(1, w / 2), h = std::max(1, h / 2);
    }
  }
  check_allocation(total * sizeof(float), "material unit mipmaps");
  texels_.reserve(total);
  for (const Image* img : images) {
    first_level_.push_back(int(levels_.size()));
    // Level 0 straight from the image, flipped so rows run bottom-up, gray premultiplied.
    Image cur = *img;
    int n = 0;
    for (;;) {
      Level L{cur.width(), cur.height(), texels_.size()};
      levels_.push_back(L);
      ++n;
      for (int j = 0; j < cur.height(); ++j) {
        const float* row = cur.pixel(0, cur.height() - 1 - j);
        for (int i = 0; i < cur.width(); ++i) {
          const float a = row[2 * i + 1];
          texels_.push_back(row[2 * i] * a);
          texels_.push_back(a);
        }
      }
      if (cur.width() == 1 && cur.height() == 1) break;
      // resize_image averages premultiplied and returns straight gray: exact area average.
      cur = resize_image(cur, std::max(1, cur.width() / 2), std::max(1, cur.height() / 2));
    }
    count_.push_back(n);
  }
}

}  // namespace pelt
