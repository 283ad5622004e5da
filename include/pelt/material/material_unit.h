#pragma once
// A material unit (paper §4.1): a small piece of the material — a lock of fur, a carpet tuft, a
// towel loop — seen from several view directions, each view an image with an alpha channel.
// The micropolygons of the pattern pass (§4.2–4.4) are textured with these images.
//
// Tilt frame. Every view direction is expressed in the unit's tilt frame (r, s, t): t is the
// tilt direction (the strand direction of a fur, §4.1 fig. 2), r the reference axis — the
// component of the surface normal n perpendicular to t, normalised — and s = t × r; (r, s, t) is
// right-handed. For a view vector v (unit, from the surface point towards the eye):
//   θ = angle between t and v, in [0, π]. θ = 0: the eye looks back down the strands from
//       beyond their tips (the paper's 10° image is nearly this); θ = π: from behind the roots
//       (its 160° image); θ = π/2: from the side.
//   φ = azimuth of v around t, from r towards s, in [0, 2π) (anisotropic units only);
//   v = sinθ cosφ r + sinθ sinφ s + cosθ t.
// An isotropic unit assumes rotation about t changes nothing (§4.1) and only uses θ.
//
// Image frame. A view's image shows the unit with the tilt axis pointing up the image, as the
// micropolygon's vertical edge pv runs along t (§4.3): the image's up axis is
// up = sinθ t − cosθ w and its right axis is right = t × w, where w = cosφ r + sinφ s (at θ = 0
// or π, where t's projection vanishes, this is the limit from nearby views). So right = N(t × v),
// the paper's horizontal edge ph, whenever sinθ > 0. The scale (world length per image height)
// is the same for every view of a unit, so a micropolygon of constant apparent size shows the
// unit at constant size. Texture coordinates as in unit_texture.h: u = 0..1 left to right,
// v = 0 at the bottom (root end) to 1 at the top.

#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/material/image_ops.h>
#include <pelt/material/unit_texture.h>

#include <string>
#include <vector>

namespace pelt {

enum class UnitKind { Isotropic, Anisotropic };

// "isotropic" / "anisotropic".
const char* unit_kind_name(UnitKind kind);

struct UnitView {
  float theta = 0.0f;     // radians, [0, π]
  float phi = 0.0f;       // radians, [0, 2π); always 0 in an isotropic unit
  Image image;            // 2 channels: linear gray (straight), alpha (coverage)
  Vec2 root{0.5f, 0.0f};  // where the strand root sits, in texture coordinates (u, v)
  float aspect = 1.0f;    // width / height of the image's footprint on the micropolygon
  std::string file;       // image file name inside the unit folder (set by load/save)
  // Provenance, kept in unit.json when known: the source picture and the rectangle of it the
  // image was cut from (from-photos), for checking and for `pelt unit info`.
  std::string source;
  CropRect crop;
};

// Invariants after finalize(): at least one view; every image non-empty with 2 channels; angles
// in range; no two views with the same direction; `texture` holds one pyramid per view, in the
// same order; `directions` the views' unit vectors in (r, s, t) coordinates.
struct MaterialUnit {
  std::string name;
  std::string description;
  UnitKind kind = UnitKind::Isotropic;
  std::vector<UnitView> views;

  // Derived by finalize().
  UnitTexture texture;
  std::vector<Vec3> directions;
  std::vector<int> by_theta;  // view indices sorted by θ (isotropic selection)

  // Validates the views (throws InputError naming `file` and the view) and builds the derived
  // data. Call after filling or changing `views`.
  void finalize(const std::string& file = "material unit");
  bool finalized() const { return texture.view_count() == int(views.size()) && !views.empty(); }
};

// Σ gray·alpha and Σ alpha of a gray + alpha image (straight gray): its alpha-weighted mean gray
// is ga / a, the mean over the covered texels.
struct GraySums {
  double ga = 0, a = 0;
  void add(const Image& gray_alpha);
  double mean(double if_empty) const { return a > 0 ? ga / a : if_empty; }
};

// Scales each view's gray so that its alpha-weighted mean (over the covered texels) is 1, and
// rebuilds the texture: the unit becomes a mean-1 modulation (UnitNormalize::View). A view with
// no coverage or no gray is left as it is. Returns each view's factor.
std::vector<float> normalize_view_gray(MaterialUnit& unit);

// The view vector for (θ, φ) in (r, s, t) coordinates: (sinθ cosφ, sinθ sinφ, cosθ); exactly
// (0, 0, ±1) at the poles θ = 0 and θ >= π (float π is a little above π, where sin < 0).
inline Vec3 unit_direction(float theta, float phi) {
  const float st = theta > 0.0f && theta < kPi ? std::sin(theta) : 0.0f;
  return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

// The image axes of view (θ, φ) in (r, s, t) coordinates, as documented above: `up` (texture +v),
// `right` (texture +u) and `toward_eye` (= unit_direction), a right-handed orthonormal triple.
struct ImageAxes {
  Vec3 right, up, toward_eye;
};
ImageAxes unit_image_axes(float theta, float phi);

}  // namespace pelt
