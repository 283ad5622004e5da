#include <pelt/material/image_ops.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace pelt {

Image crop_image(const Image& image, const CropRect& rect) {
  PELT_CHECK(rect.w > 0 && rect.h > 0) << rect.w << "x" << rect.h;
  const int c = image.channels();
  check_allocation(checked_mul(checked_mul(size_t(rect.w), size_t(rect.h)), size_t(c) * sizeof(float)),
                   "a cropped image");
  Image out(rect.w, rect.h, c, 0.0f);
  const int x0 = std::max(0, rect.x), x1 = std::min(image.width(), rect.x + rect.w);
  const int y0 = std::max(0, rect.y), y1 = std::min(image.height(), rect.y + rect.h);
  for (int y = y0; y < y1; ++y) {
    if (x1 <= x0) break;
    std::copy(image.pixel(x0, y), image.pixel(x0, y) + size_t(x1 - x0) * c,
              out.pixel(x0 - rect.x, y - rect.y));
  }
  return out;
}

namespace {

// A sparse 1-D resampling filter: output i reads taps [begin[i], begin[i+1]) of (index, weight).
struct Filter1D {
  std::vector<int> begin;
  std::vector<int> index;
  std::vector<float> weight;
};

Filter1D make_filter(int in, int out) {
  Filter1D f;
  f.begin.reserve(size_t(out) + 1);
  f.begin.push_back(0);
  if (out < in) {
    // Area average: output i covers source [i*s, (i+1)*s).
    const double s = double(in) / out;
    for (int i = 0; i < out; ++i) {
      const double a = i * s, b = (i + 1) * s;
      for (int j = int(std::floor(a)); j < int(std::ceil(b)) && j < in; ++j) {
        const double overlap = std::min(b, double(j + 1)) - std::max(a, double(j));
        if (overlap > 1e-12) {
          f.index.push_back(j);
          f.weight.push_back(float(overlap / s));
        }
      }
      f.begin.push_back(int(f.index.size()));
    }
  } else {
    // Linear interpolation between source pixel centres (identity when in == out).
    const double s = double(in) / out;
    for (int i = 0; i < out; ++i) {
      const double x = std::clamp((i + 0.5) * s - 0.5, 0.0, double(in - 1));
      const int j = std::min(int(x), in - 1);
      const double t = x - j;
      f.index.push_back(j);
      f.weight.push_back(float(1.0 - t));
      if (t > 0.0 && j + 1 < in) {
        f.index.push_back(j + 1);
        f.weight.push_back(float(t));
      }
      f.begin.push_back(int(f.index.size()));
    }
  }
  return f;
}

}  // namespace

Image resize_image(const Image& image, int width, int height) {
  PELT_CHECK(width > 0 && height > 0 && !image.empty()) << width << "x" << height;
  const int c = image.channels(), w = image.width(), h = image.height();
  const bool alpha = c == 2 || c == 4;
  const int ac = c - 1;
  // Premultiplied copy of the source.
  std::vector<float> src(image.data());
  if (alpha) {
    for (size_t p = 0; p < image.pixel_count(); ++p)
      for (int k = 0; k < ac; ++k) src[p * c + k] *= src[p * c + ac];
  }
  // Horizontal pass: h rows of `width` pixels.
  const Filter1D fx = make_filter(w, width), fy = make_filter(h, height);
  check_allocation(checked_mul(checked_mul(size_t(width), size_t(h)), size_t(c) * sizeof(float)),
                   "a resized image");
  std::vector<float> mid(size_t(width) * h * c, 0.0f);
  for (int y = 0; y < h; ++y) {
    const float* row = src.data() + size_t(y) * w * c;
    float* dst = mid.data() + size_t(y) * width * c;
    for (int i = 0; i < width; ++i) {
      for (int k = 0; k < c; ++k) {
        float acc = 0.0f;
        for (int t = fx.begin[i]; t < fx.begin[i + 1]; ++t)
          acc += fx.weight[t] * row[size_t(fx.index[t]) * c + k];
        dst[size_t(i) * c + k] = acc;
      }
    }
  }
  // Vertical pass.
  Image out(width, height, c);
  float* o = out.data().data();
  for (int j = 0; j < height; ++j) {
    for (int x = 0; x < width; ++x) {
      for (int k = 0; k < c; ++k) {
        float acc = 0.0f;
        for (int t = fy.begin[j]; t < fy.begin[j + 1]; ++t)
          acc += fy.weight[t] * mid[(size_t(fy.index[t]) * width + x) * c + k];
        o[(size_t(j) * width + x) * c + k] = acc;
      }
    }
  }
  if (alpha) {
    for (size_t p = 0; p < out.pixel_count(); ++p) {
      const float a = o[p * c + ac];
      for (int k = 0; k < ac; ++k) o[p * c + k] = a > 1e-8f ? o[p * c + k] / a : 0.0f;
    }
  }
  return out;
}

}  // namespace pelt
