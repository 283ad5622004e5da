#include <pelt/material/unit_texture.h>

#include <algorithm>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/material/image_ops.h>

namespace pelt {

namespace {

// Fraction of texels whose alpha, scaled by `s`, reaches `threshold`.
double coverage(const Image& img, float s, float threshold) {
  size_t n = 0;
  const auto& d = img.data();
  for (size_t i = 1; i < d.size(); i += 2) n += d[i] * s >= threshold;
  return double(n) / double(img.pixel_count());
}

// The smallest alpha scale s >= 1 that brings `img`'s coverage at `threshold` up to `target`
// (bisection; coverage grows with s in steps). Levels that already cover enough keep s = 1:
// scaling down could only make strands vanish, which is the failure this exists to prevent.
float coverage_scale(const Image& img, double target, float threshold) {
  if (coverage(img, 1.0f, threshold) >= target) return 1.0f;
  float lo = 1.0f, hi = 16.0f;
  for (int it = 0; it < 24; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (coverage(img, mid, threshold) < target)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

// Appends the lengths of the runs of texels with alpha >= threshold along each row of `img`.
void add_runs(const Image& img, float threshold, std::vector<int>& runs) {
  for (int y = 0; y < img.height(); ++y) {
    const float* row = img.pixel(0, y);
    int len = 0;
    for (int x = 0; x <= img.width(); ++x) {
      if (x < img.width() && row[2 * x + 1] >= threshold) {
        ++len;
      } else if (len > 0) {
        runs.push_back(len);
        len = 0;
      }
    }
  }
}

}  // namespace

UnitTexture::UnitTexture(const std::vector<const Image*>& images, bool preserve_coverage) {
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
  std::vector<int> runs;
  for (const Image* img : images) add_runs(*img, kCoverageThreshold, runs);
  if (!runs.empty()) {
    std::nth_element(runs.begin(), runs.begin() + runs.size() / 2, runs.end());
    strand_width_ = float(runs[runs.size() / 2]);
  }
  for (const Image* img : images) {
    first_level_.push_back(int(levels_.size()));
    // Level 0 straight from the image, flipped so rows run bottom-up, gray premultiplied.
    Image cur = *img;
    const double coverage0 = coverage(cur, 1.0f, kCoverageThreshold);
    int n = 0;
    for (;;) {
      Level L{cur.width(), cur.height(), texels_.size()};
      levels_.push_back(L);
      // Coarser levels: alpha scaled so the alpha test passes on the same fraction of the image
      // as at level 0 (the next level is still averaged from the unscaled one).
      const float s = preserve_coverage && n > 0 ? coverage_scale(cur, coverage0, kCoverageThreshold) : 1.0f;
      ++n;
      for (int j = 0; j < cur.height(); ++j) {
        const float* row = cur.pixel(0, cur.height() - 1 - j);
        for (int i = 0; i < cur.width(); ++i) {
          const float a = std::min(1.0f, row[2 * i + 1] * s);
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
  // Per level, the largest alpha among the (clamped) 2 x 2 texels a bilinear lookup with corner
  // texel (i, j) reads, i, j from -1: (w + 1) x (h + 1) entries.
  for (Level& L : levels_) {
    L.pad_offset = padded_.size();
    for (int j = -1; j <= L.height; ++j)
      for (int i = -1; i <= L.width; ++i) {
        const size_t t = L.offset + 2 * (size_t(std::clamp(j, 0, L.height - 1)) * L.width +
                                         size_t(std::clamp(i, 0, L.width - 1)));
        padded_.push_back(texels_[t]), padded_.push_back(texels_[t + 1]);
      }
    L.amax_offset = amax_.size();
    const float* t = texels_.data() + L.offset;
    auto alpha = [&](int i, int j) {
      i = std::clamp(i, 0, L.width - 1), j = std::clamp(j, 0, L.height - 1);
      return t[2 * (size_t(j) * L.width + i) + 1];
    };
    for (int j = -1; j < L.height; ++j)
      for (int i = -1; i < L.width; ++i)
        amax_.push_back(
            std::max(std::max(alpha(i, j), alpha(i + 1, j)), std::max(alpha(i, j + 1), alpha(i + 1, j + 1))));
  }
}

UnitTexture::UvBox UnitTexture::support(int view, int k, float cutoff) const {
  UvBox box;
  if (cutoff <= 0.0f) return box;
  const Level& L = level(view, k);
  const LevelView lv = level_view(L);
  int i0 = L.width, i1 = -2, j0 = L.height, j1 = -2;
  for (int j = -1; j < L.height; ++j)
    for (int i = -1; i < L.width; ++i)
      if (lv.bound(Tap{i, j, 0, 0}) + kBoundMargin >= cutoff)
        i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
  if (i1 < i0) return UvBox{0, 0, 0, 0};  // nowhere
  // A lookup with corner texel i reads x = u w - 0.5 in [i, i + 1): u in [(i + 0.5) / w, (i + 1.5) / w).
  // Widened by a margin for the rounding of the coordinates a cropped quad interpolates.
  constexpr float kMargin = 1e-3f;
  box.u0 = std::max(0.0f, (float(i0) + 0.5f) / float(L.width) - kMargin);
  box.u1 = std::min(1.0f, (float(i1) + 1.5f) / float(L.width) + kMargin);
  box.v0 = std::max(0.0f, (float(j0) + 0.5f) / float(L.height) - kMargin);
  box.v1 = std::min(1.0f, (float(j1) + 1.5f) / float(L.height) + kMargin);
  return box;
}

}  // namespace pelt
