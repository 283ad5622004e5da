#pragma once
// Fidelity metrics: how close a render (A, pelt's) is to a reference (B, a path-traced render of
// the same groom). docs/fidelity.md says what each number means, its range, which way is better
// and what the two-groom ceiling is.
//
// Conventions. Luminance L is Rec. 709 luminance of the linear colour (gray_from_rgb). Coverage
// is the alpha channel or a keyed backdrop (CoverageKey); a pixel is "covered" when its coverage
// is at least `covered_threshold`. Values marked "display" are the premultiplied luminance
// (coverage x L, i.e. the image composited over black) clamped to [0, 1] and sRGB-encoded, as the
// picture is seen; every other statistic is on linear luminance. A statistic that is undefined for
// the inputs (nothing covered, a flat image) is NaN.

#include <pelt/core/image.h>
#include <pelt/core/math.h>

#include <array>
#include <cstddef>
#include <limits>
#include <string>

namespace pelt::metrics {

// How an image's coverage is found.
struct CoverageKey {
  enum class Mode {
    Auto,   // the alpha channel when it is not 1 everywhere; else the border's colour when at least
            // half of the border shares it (a render over a plain backdrop); else fully covered
    Alpha,  // the alpha channel (fully covered when the image has none)
    Color,  // pixels within `tolerance` of `color` are backdrop, every other pixel is covered
    None,   // fully covered
  };
  Mode mode = Mode::Auto;
  Vec3 color{1.0f};                 // sRGB-encoded, components in [0, 1] (Color mode)
  float tolerance = 3.0f / 255.0f;  // largest per-channel sRGB difference still counted as backdrop
};

// Parses "auto", "alpha", "none" or "#rrggbb"; throws UsageError otherwise.
CoverageKey parse_coverage_key(const std::string& text);

// An image with the name messages use for it (its file).
struct NamedImage {
  Image image;
  std::string name;
};

struct CompareOptions {
  int scale_px = 8;    // the fur's scale (>= 2): low-pass SSIM block, strand-contrast high-pass window
  int coarse_px = 32;  // the large-scale-shading SSIM block
  int band_px = 6;     // half-width of the band around the silhouette
  double covered_threshold = 0.5;  // coverage at which a pixel counts as covered
  double black_threshold = 0.01;   // linear luminance below which a covered pixel is "black"
  int dark_radius_px = 2;          // "the reference is dark there": within this many pixels
  CoverageKey key;                 // for A, B and the body
};

// Directional statistics of an image's fine-scale luminance gradients (structure tensor of the
// high-passed luminance inside the covered interior).
struct GradientStats {
  double coherence = 0;        // (l1 - l2) / (l1 + l2) of the tensor averaged over the interior
  double local_coherence = 0;  // the same per scale_px window, averaged weighted by the window's energy
  double orientation_deg = 0;  // dominant streak direction, [0, 180): 0 = horizontal, 90 = vertical
};

// Per-image statistics.
struct ImageStats {
  std::string key;                 // how coverage was found: "alpha", "key #rrggbb" or "none"
  size_t covered_px = 0;           // pixels with coverage >= covered_threshold
  double mean_luminance = 0;       // sum(coverage * L) / sum(coverage)
  double strand_contrast = 0;      // RMS(L - lowpass(L)) / mean(L) over the covered interior; with a
                                   // twin, of the picture without its noise
  double strand_contrast_raw = 0;  // the same with the noise (equal to strand_contrast without a twin)
  double noise_fraction =
      std::numeric_limits<double>::quiet_NaN();  // with a twin: the noise's
                                                 // share of the high-pass energy (NaN without one)
  GradientStats gradients;
  std::array<double, 7> quantiles{};  // of L over the covered pixels, at kQuantileLevels
  size_t black_px = 0;                // covered pixels with L < black_threshold
  double black_fraction = 0;          // black_px / covered_px
};

inline constexpr std::array<double, 7> kQuantileLevels = {0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99};

struct CompareResult {
  int width = 0, height = 0;
  ImageStats a, b;
  std::string body_key;  // empty without a body image

  double coverage_iou = 0;      // sum(min(cov_a, cov_b)) / sum(max(cov_a, cov_b))
  bool band_from_body = false;  // the band's outline: the body's (true) or the reference's
  size_t band_px = 0;           // pixels in the band
  double band_iou = 0;          // coverage IoU inside the band
  // Coverage outside the bare body (sum of coverage over pixels the body does not cover), with a
  // body image only: fur standing out past the outline.
  double beyond_body_a = 0, beyond_body_b = 0;

  double ssim = 0;          // display luminance, Gaussian 11 / 1.5, over the union of coverage
  double ssim_lowpass = 0;  // both downsampled by scale_px first
  double ssim_coarse = 0;   // both downsampled by coarse_px first

  double mean_luminance_ratio = 0;   // a.mean_luminance / b.mean_luminance
  double strand_contrast_ratio = 0;  // a.strand_contrast / b.strand_contrast
  double coherence_diff = 0;         // a - b
  double local_coherence_diff = 0;   // a - b
  double orientation_diff_deg = 0;   // smallest angle between the two orientations, [0, 90]
  double luminance_w1 = 0;           // Wasserstein-1 distance of the two luminance distributions / b's mean

  // Covered pixels of A darker than the reference's darkest 1 % (dark_threshold, the 1 % quantile
  // of B's luminance over its covered pixels) where the reference has no such dark covered pixel
  // within dark_radius_px: black fringes and holes the reference does not have.
  double dark_threshold = 0;
  size_t dark_outliers_px = 0;
  double dark_outliers_fraction = 0;  // of A's covered pixels
};

// Compares render `a` against reference `b`, optionally with the bare body's image for the band,
// and with b's twin: the same scene rendered again by the same path tracer with another sampling
// (noise) seed, and nothing else changed. A path-traced reference at a few samples per pixel holds
// much of its fine-scale energy as noise, which is no strand structure; with the twin, b's strand
// contrast and gradient statistics are estimated for the picture without its noise (the noise's
// energy and structure tensor, from the difference of the two, subtracted); `twin_a` does the same
// for a (when a is itself path-traced: the two-groom ceiling). Throws InputError naming the file
// when the sizes differ or a pixel is not finite.
CompareResult compare_images(const NamedImage& a, const NamedImage& b, const NamedImage* body,
                             const CompareOptions& options, const NamedImage* twin = nullptr,
                             const NamedImage* twin_a = nullptr);

// The coverage (0..1, one channel) of an image under a key; `used` gets the key's description.
Image coverage_of(const Image& image, const CoverageKey& key, std::string* used = nullptr);

// The difference of the two pictures' display luminance, d = display(A) - display(B), as an RGB
// image: black where they agree, orange where A is brighter, blue where it is darker, at
// |d| * gain (clamped). Same size checks as compare_images.
Image difference_image(const NamedImage& a, const NamedImage& b, const CompareOptions& options,
                       float gain = 4.0f);

}  // namespace pelt::metrics
