#include <pelt/core/image.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace pelt {

Image::Image(int width, int height, int channels, float fill)
    : width_(width), height_(height), channels_(channels) {
  PELT_CHECK(width >= 0 && height >= 0 && channels >= 1 && channels <= 4)
      << width << "x" << height << "x" << channels;
  const size_t n = size_t(width) * size_t(height) * size_t(channels);
  check_allocation(n * sizeof(float), "an image buffer");
  data_.assign(n, fill);
}

void Image::reshape(int width, int height, int channels) {
  PELT_CHECK(width >= 0 && height >= 0 && channels >= 1 && channels <= 4)
      << width << "x" << height << "x" << channels;
  const size_t n = size_t(width) * size_t(height) * size_t(channels);
  check_allocation(n * sizeof(float), "an image buffer");
  width_ = width, height_ = height, channels_ = channels;
  data_.resize(n);
}

Image Image::converted(int channels) const {
  if (channels == channels_) return *this;
  Image out(width_, height_, channels);
  const size_t n = pixel_count();
  for (size_t i = 0; i < n; ++i) {
    const float* s = data_.data() + i * channels_;
    float* d = out.data_.data() + i * channels;
    float rgb[3], a = 1.0f;
    switch (channels_) {
      case 1:
        rgb[0] = rgb[1] = rgb[2] = s[0];
        break;
      case 2:
        rgb[0] = rgb[1] = rgb[2] = s[0];
        a = s[1];
        break;
      default:
        rgb[0] = s[0], rgb[1] = s[1], rgb[2] = s[2];
        if (channels_ == 4) a = s[3];
    }
    switch (channels) {
      case 1:
        d[0] = gray_from_rgb(rgb[0], rgb[1], rgb[2]);
        break;
      case 2:
        d[0] = gray_from_rgb(rgb[0], rgb[1], rgb[2]);
        d[1] = a;
        break;
      case 3:
        std::copy(rgb, rgb + 3, d);
        break;
      default:
        std::copy(rgb, rgb + 3, d);
        d[3] = a;
    }
  }
  return out;
}

float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float v) {
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgb8_to_linear(uint8_t v) {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = srgb_to_linear(float(i) / 255.0f);
    return t;
  }();
  return table[v];
}

uint8_t linear_to_srgb8(float v) {
  if (!(v > 0.0f)) return 0;  // also maps NaN to 0
  if (v >= 1.0f) return 255;
  return static_cast<uint8_t>(std::lround(linear_to_srgb(v) * 255.0f));
}

}  // namespace pelt
