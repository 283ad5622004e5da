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

// `surface`: RGBA (alpha = seen); `pattern`: gray + coverage. Pixels the pattern covers where the
// surface was not drawn (the fur's silhouette beyond the mesh) take the nearest drawn surface
// colour within `fill_radius` pixels, so no black fringe appears even without an offset surface.
Image composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background,
                          int fill_radius = 8);
// The same into `out` (RGBA, reshaped; its buffer is reused from frame to frame).
void composite_per_pixel(const Image& surface, const Image& pattern, const Vec4& background, Image& out,
                         int fill_radius = 8);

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
