#pragma once
// Single-channel float images and the filters the fidelity metrics are built from: box filters
// and block downsampling, the Gaussian-window SSIM of Wang et al. 2004, a Euclidean distance
// transform and a square min/max filter. Every filter clips its window at the image border and
// renormalises over the pixels that are there, so it works on images of any size (down to 1x1).

#include <cstddef>
#include <vector>

namespace pelt::metrics {

struct Plane {
  int width = 0, height = 0;
  std::vector<float> v;  // row-major from the top row

  Plane() = default;
  Plane(int w, int h, float fill = 0.0f) : width(w), height(h), v(size_t(w) * size_t(h), fill) {}
  size_t size() const { return v.size(); }
  float& at(int x, int y) { return v[size_t(y) * width + x]; }
  float at(int x, int y) const { return v[size_t(y) * width + x]; }
};

// Mean over a (2 * radius + 1)^2 square centred on each pixel, clipped at the border.
Plane box_filter(const Plane& p, int radius);
// Averages factor x factor blocks into one pixel (the last row and column of blocks may be
// partial: they average what they hold). factor 1 returns a copy.
Plane downsample(const Plane& p, int factor);
// Maximum over a (2 * radius + 1)^2 square (a dilation for masks of 0 and 1).
Plane max_filter(const Plane& p, int radius);

// The SSIM map of two planes holding values in [0, 1] (display-encoded), with the standard
// constants C1 = (0.01)^2, C2 = (0.03)^2 and a Gaussian window of 11 taps, sigma 1.5.
Plane ssim_map(const Plane& a, const Plane& b);

// For every pixel, the Euclidean distance in pixels to the nearest pixel where `seed` is
// non-zero (infinity when there is none). Exact (Felzenszwalb & Huttenlocher's lower envelope).
Plane distance_to(const Plane& seed);

// 1 on the pixels of a 0/1 mask that touch the other side (a 4-neighbour with the other value),
// on both sides of the outline; 0 elsewhere. The image border is not an outline.
Plane outline(const Plane& mask);

}  // namespace pelt::metrics
