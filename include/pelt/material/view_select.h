#pragma once
// Which image of a material unit textures a micropolygon (paper §4.3, last paragraph): the view
// direction is expressed in the surface point's tilt frame (material_unit.h) and matched against
// the unit's sampled views.
//
// nearest (the paper): isotropic units take the view whose θ is nearest; anisotropic units the
//   view whose direction is nearest on the sphere (largest dot product). Ties go to the view
//   listed first.
// blend (beyond the paper; weights sum to 1, exactly {i, 1} on a sampled view, continuous):
//   isotropic: linear in θ between the two sampled angles either side of θ; outside the sampled
//   range, the end view alone.
//   anisotropic: the three nearest views by chord distance c_i = |d − d_i|, weighted
//   w_i ∝ 1/c_i − 1/c_4, where c_4 is the fourth-nearest distance (2, the largest chord, when the
//   unit has fewer than four views). A view's weight falls to 0 exactly as it stops being among
//   the three nearest, so the weights change continuously as the direction moves; they grow
//   without bound at a sample, and a direction within 1e-5 of a sample returns that view alone.
//   (Where four or more views are equally near, e.g. on the axis of a ring of views at one θ, the
//   three listed first share equally.) Being vector based, both modes are correct across the
//   φ = 0/2π seam and at the poles θ = 0 and π, where φ has no meaning.
// Both are allocation-free and cost one pass over the views.

#include <pelt/core/math.h>
#include <pelt/core/names.h>
#include <pelt/material/material_unit.h>

#include <array>
#include <filesystem>

namespace pelt {

// How a micropolygon's image is chosen from the unit's views: the nearest one, or a blend of up
// to three (the scene file's unit.select).
enum class UnitSelect { Nearest, Blend };
inline constexpr auto kUnitSelectNames =
    name_table<UnitSelect>({{UnitSelect::Nearest, "nearest"}, {UnitSelect::Blend, "blend"}});
// How the unit's gray enters the picture (the scene file's unit.normalize). A unit's images hold
// the material lit the way it was photographed or synthesised, and the BTF shades the pattern
// again; with a BTF the unit should only add strand structure and coverage, so `View` rescales
// each view's gray to an alpha-weighted mean of 1 (a mean-1 modulation of the BTF's radiance,
// which then owns all view and light dependence). `None` keeps the gray as stored (the paper).
// `Auto`: `View` when a BTF shades the pattern, `None` otherwise (the pattern alone is a picture).
enum class UnitNormalize { Auto, View, None };
inline constexpr auto kUnitNormalizeNames = name_table<UnitNormalize>(
    {{UnitNormalize::Auto, "auto"}, {UnitNormalize::View, "view"}, {UnitNormalize::None, "none"}});
// The scene file's "unit" section (docs/scene.md).
struct UnitDesc {
  std::filesystem::path path;  // a material unit folder (unit.json + images); empty = no pattern pass
  UnitSelect select = UnitSelect::Nearest;
  UnitNormalize normalize = UnitNormalize::Auto;
};

struct ViewWeight {
  int index = -1;
  float weight = 0.0f;
};

// Up to three views with positive weights summing to 1, heaviest first.
struct ViewChoice {
  std::array<ViewWeight, 3> views{};
  int count = 0;
};

// The nearest sampled view: one entry of weight 1. The unit must be finalized.
ViewChoice select_view(const MaterialUnit& unit, float theta, float phi);
// Up to three views blended as described above.
ViewChoice blend_views(const MaterialUnit& unit, float theta, float phi);
// select_view or blend_views, by the scene's `unit.select`.
ViewChoice choose_views(const MaterialUnit& unit, UnitSelect mode, float theta, float phi);

// The tilt frame of a surface point: t the unit tilt direction, r the reference axis (the part
// of the normal n perpendicular to t), s = t × r. Where n is (nearly) parallel to t the part of
// `fallback` perpendicular to t is used, and if that vanishes too, any stable perpendicular.
struct TiltFrame {
  Vec3 r, s, t;
};
TiltFrame make_tilt_frame(const Vec3& t, const Vec3& n, const Vec3& fallback = Vec3(1, 0, 0));

struct ViewAngles {
  float theta = 0.0f;  // [0, π]
  float phi = 0.0f;    // [0, 2π); 0 where v is along ±t
};
// (θ, φ) of the unit view vector v (surface point to eye) in `frame`.
ViewAngles view_angles(const TiltFrame& frame, const Vec3& v);
// view_angles(frame, v).theta alone (the same value), for callers that do not need phi.
float view_theta(const TiltFrame& frame, const Vec3& v);

}  // namespace pelt
