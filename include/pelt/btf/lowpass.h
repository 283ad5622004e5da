#pragma once
// The low-pass filter "about texture coordinates" (§3): one (view, light) image of the material,
// blurred and downsampled over (u, v) to K x K texels of linear RGB.
//
// Three steps, each preserving the image's mean exactly (up to rounding), so the K = 1 value is
// the plain mean of the image and every K gives the same overall mean:
//  1. area-weighted resampling (each output pixel the exact average of the source area it covers,
//     fractional pixels included) to an intermediate grid of 4K x 4K;
//  2. a Gaussian blur with σ = 0.4 output texel (1.6 intermediate pixels), circular — the patch
//     tiles, so the filter wraps around like uv does;
//  3. the average of each 4 x 4 block, one per output texel.
// The effective kernel is a box of one texel convolved with a Gaussian of σ = 0.4 texel
// (standard deviation ≈ 0.49 texel, about a Gaussian prefilter of half the output spacing):
// smooth enough not to alias, narrow enough to keep what K texels can hold.

#include <pelt/core/image.h>
#include <pelt/core/math.h>

#include <vector>

namespace pelt {

// Filters `image` (1 to 4 channels; gray is replicated to RGB, alpha ignored) to K x K texels:
// out[(j * K + i)] with i along the image's columns (u) and j = 0 at the image's bottom row (v up).
// K must be >= 1 and at most the image's width and height (PELT_CHECK).
std::vector<Vec3> lowpass_image(const Image& image, int k);

}  // namespace pelt
