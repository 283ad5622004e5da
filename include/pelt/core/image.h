#pragma once
// Image buffers. An Image is `width x height` pixels of `channels` floats (1 = gray, 2 = gray +
// alpha, 3 = RGB, 4 = RGBA), row-major from the top row, channels interleaved. Colour is linear
// (sRGB primaries, linear transfer); the sRGB transfer is applied only when reading or writing
// 8-bit files. Alpha is straight (not premultiplied).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pelt {

class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, float fill = 0.0f);

  // Makes this a width x height x channels image, keeping the buffer when it is large enough:
  // the pixel values are then unspecified (for per-frame buffers whose every pixel is written).
  void reshape(int width, int height, int channels);

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  size_t pixel_count() const { return size_t(width_) * size_t(height_); }

  float* pixel(int x, int y) { return data_.data() + (size_t(y) * width_ + x) * channels_; }
  const float* pixel(int x, int y) const { return data_.data() + (size_t(y) * width_ + x) * channels_; }
  float& at(int x, int y, int c) { return pixel(x, y)[c]; }
  float at(int x, int y, int c) const { return pixel(x, y)[c]; }

  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  // A copy with `channels` channels: gray expands to RGB, RGB gains alpha 1, RGBA to gray uses the
  // luminance weights of gray_from_rgb(), and so on.
  Image converted(int channels) const;

 private:
  int width_ = 0, height_ = 0, channels_ = 0;
  std::vector<float> data_;
};

// sRGB transfer (IEC 61966-2-1), exact piecewise form.
float srgb_to_linear(float v);
float linear_to_srgb(float v);
// 8-bit sRGB code to linear, via a 256-entry table.
float srgb8_to_linear(uint8_t v);
// Linear to 8-bit sRGB code, rounded, clamped to [0, 255].
uint8_t linear_to_srgb8(float v);

// Gray from linear RGB: Rec. 709 / sRGB luminance weights (0.2126, 0.7152, 0.0722). The paper
// (§4.1) only says colour images "are converted to gray-scaled images"; luminance of the linear
// values keeps the gray level proportional to reflected light, which the BTF product needs.
inline float gray_from_rgb(float r, float g, float b) {
  return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

}  // namespace pelt
