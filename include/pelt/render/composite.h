#pragma once
// Compositing the pattern with the surface shading (paper §4.5).
//
// Per pixel: final = surface × pattern gray, with the pattern's coverage as the silhouette:
//   rgb = cov · (surface · gray) + (1 − cov) · background.
// Per image: each micropolygon was already drawn with its own tint (the surface shading at its
// sampling point, see per_image_tints), so final = cov · pattern rgb + (1 − cov) · background.
// Backgrounds may be transparent (alpha < 1): the result is then straight (unpremultiplied) RGBA.

#include <pelt/core/image.h>
#include <pelt/core/names.h>
#include <pelt/core/simd.h>
#include <pelt/raster/camera.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/surface_pass.h>

#include <vector>

namespace pelt {

// How the two layers meet: per pixel (the pattern's gray modulates the surface layer under it)
// or per image (each micropolygon tinted by the surface layer at its point).
enum class CompositeMode { PerPixel, PerImage };
inline constexpr auto kCompositeModeNames = name_table<CompositeMode>(
    {{CompositeMode::PerPixel, "per_pixel"}, {CompositeMode::PerImage, "per_image"}});

// The pattern's local mean gray (pattern.local_mean): the coverage-weighted mean gray of a gray +
// coverage image over blocks of `block` x `block` pixels (block rows from the image's top, columns
// from its left; the last ones partial). Each block's factor is 1 over its mean (1 where it
// covers nothing); a pixel's factor is interpolated bilinearly between the blocks' centres,
// first along the column, then along the row (the GL backend's composite.frag does the same).
class LocalMean {
 public:
  // Builds the blocks of `pattern` (2 channels; block >= 1): start(), add_region() over the
  // whole image, finish(). Reuses its buffers.
  void build(const Image& pattern, int block);
  // The same in parts, for a pass that writes the pattern region by region (the pattern pass,
  // tile by tile, while the region is in cache): start() for a W x H image, add_region() for
  // regions that together cover it, each made of whole blocks (its corners on multiples of the
  // block, or on the image's edge), from any threads at once (regions apart), then finish().
  void start(int width, int height, int block);
  void add_region(const Image& pattern, int x0, int y0, int x1, int y1);
  void finish();
  // Multiplies the gray of every covered pixel of `pattern` (the image build() read) by its
  // factor: the pattern becomes a mean-1 modulation at the blocks' scale.
  void apply(Image& pattern) const;
  int block() const { return block_; }
  int blocks_x() const { return bw_; }
  int blocks_y() const { return bh_; }
  // Block (bx, by)'s means over its pixels: of gray x coverage, of coverage.
  Vec2 mean_at(int bx, int by) const { return means_[size_t(by) * size_t(bw_) + size_t(bx)]; }
  float factor_at_block(int bx, int by) const { return factor_[size_t(by) * size_t(bw_) + size_t(bx)]; }
  // The interpolated factor at pixel (x, y).
  float factor(int x, int y) const;
  // The blocks and weight of the interpolation along one axis at pixel coordinate i: blocks i0,
  // i1 (clamped to the image's: i1 = i0 at the edges) and the weight f of i1.
  struct Tap {
    int i0, i1;
    float f;
  };
  static Tap tap(int i, int block, int blocks);
  // Row y's factors interpolated between its two block rows, one per block column, plus a copy
  // of the last (for factor_at).
  void row_factors(int y, std::vector<float>& out) const;
  // Pixel x's factor from its row's row_factors(): factor(x, y) bit for bit.
  PELT_INLINE float factor_at(int x, const std::vector<float>& row) const {
    const Tap& t = tx_[size_t(x)];
    const float a = row[size_t(t.i0)], b = row[size_t(t.i0) + (t.i1 > t.i0 ? 1 : 0)];
    return a + t.f * (b - a);
  }

 private:
  int block_ = 0, bw_ = 0, bh_ = 0;
  std::vector<Vec2> means_;
  std::vector<float> factor_;
  std::vector<Tap> tx_;  // per pixel column, for tx_width_ and tx_block_
  int tx_width_ = -1, tx_block_ = -1;
};

// `surface`: RGBA (alpha = seen); `pattern`: gray + coverage. Pixels the pattern covers where the
// surface was not drawn (the fur's silhouette beyond the mesh) take the nearest drawn surface
// colour within `fill_radius` pixels, so no black fringe appears even without an offset surface.
// With `local` (built from `pattern`): the gray of every covered pixel of `pattern` is first
// multiplied by its factor (LocalMean::apply, in the same pass), in place.
void composite_per_pixel(const Image& surface, Image& pattern, const LocalMean& local, const Vec4& background,
                         Image& out, int fill_radius = 8);
Image composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background,
                          int fill_radius = 8);
// The same into `out` (RGBA, reshaped; its buffer is reused from frame to frame).
void composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background, Image& out,
                         int fill_radius = 8);

// The block size of LocalMean for a frame: `fraction` of the micropolygon height `height` (world
// units) in pixels at the distance of the centre of `bounds`, rounded to the nearest power of two
// (in log: so that blocks tile the pattern pass's 64-pixel tiles), at most 64; 0 (no local mean)
// when that is under 1.5 pixels or `fraction` is 0.
int local_mean_block_for(const Camera& cam, const Bounds& bounds, float height, float fraction);

// The fill radius that reaches every pixel a tuft can put outside the drawn surface: a tuft
// stands out past the outline by up to its apparent height, so the micropolygon height `height`
// (world units) in pixels at the nearest point of `bounds` (the body, fur included when grown by
// `height`), rounded up, at least 8 (the fixed radius before) and at most `max_radius`. A fixed
// radius left the tips of long tufts (a towel's loops, fur seen close) black.
int fill_radius_for(const Camera& cam, const Bounds& bounds, float height, int max_radius = 48);

// `pattern`: RGB + coverage (already tinted per micropolygon) or gray + coverage.
Image composite_over(const Image& pattern, const Vec4& background);
void composite_over(const Image& pattern, const Vec4& background, Image& out);

// Per-image tints (§4.5): the surface shading at each micropolygon's sampling point, read from
// the surface layer at the point's projection when the point is visible there (its depth matches
// the layer's within `depth_tolerance`, in world units along the view axis),
// otherwise computed at the point itself with `shader`, which handles occluding boundaries.
// `points_shade` gives the shading inputs of each micropolygon's point.
std::vector<Vec3> per_image_tints(const Camera& cam, const std::vector<Micropolygon>& mps,
                                  const SurfaceLayer& surface, const SurfaceShader& shader,
                                  const std::vector<ShadePoint>& points_shade, float depth_tolerance,
                                  size_t* computed_at_point = nullptr);

}  // namespace pelt
