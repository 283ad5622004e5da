#pragma once
// Tilt directions (§4.1, fig. 2; §5: "directed toward the tail of the bunny ... elevated by 30°
// from the surface"). At each sampling point with unit smooth normal n, a field gives a world
// direction f (scene key tilt.mode):
//   normal     f = n (the tilt is n whatever the elevation)
//   direction  f = tilt.direction
//   toward     f = tilt.point - p          (point defaults to the mesh's bounds centre)
//   away       f = p - tilt.point
//   vertex     f = the mesh's per-vertex tilts interpolated with the point's barycentrics
// f is projected into the tangent plane and normalised to the azimuth a; the tilt is
//   t = cos(e) a + sin(e) n,  e = elevation_deg,
// so the angle between t and the tangent plane is exactly e. Per-vertex directions are treated
// like every other field: their own elevation is discarded and elevation_deg applies, so one
// scene key sets how far the fur stands up whatever the field's source.
//
// Where the projection vanishes (f parallel to n: the pole of a `direction` field, the spot right
// under a `toward` point) the azimuth is undefined. There the tilt rises smoothly to the normal:
// with s = |f projected| / |f| (the sine of the angle between f and n) below kTiltFallbackSine,
// the elevation is raised from e toward 90° by a smoothstep of s / kTiltFallbackSine, reaching
// exactly n at s = 0. Since cos(90°) = 0 multiplies the ill-defined a, t is a continuous function
// of f and n everywhere, never NaN, and looks like the whorl where real fur parts. (Blending a
// toward some fixed tangent instead could cancel to zero and would pick a direction the field
// does not have.)
//
// Jitter (tilt.jitter_deg = J > 0): t is replaced by a direction drawn uniformly (by solid angle)
// from the cone of half-angle J around it: cos(theta) uniform in [cos J, 1], azimuth uniform in
// [0, 2pi). So P(theta <= x) = (1 - cos x) / (1 - cos J). A jittered tilt that would point into
// the surface (t . n < 0, possible only when J > e) is mirrored in the tangent plane; for J <= e
// the stated distribution is exact. Each point draws from its own generator, seeded by
// (tilt.seed, point index), so results are the same on any thread count.

#include <pelt/core/names.h>
#include <pelt/geometry/mesh.h>
#include <pelt/sampling/surface_points.h>

#include <optional>
#include <string>

namespace pelt {

// The scene file's "tilt" section (docs/scene.md).
enum class TiltMode { Normal, Direction, Toward, Away, Vertex };
inline constexpr auto kTiltModeNames = name_table<TiltMode>({{TiltMode::Normal, "normal"},
                                                             {TiltMode::Direction, "direction"},
                                                             {TiltMode::Toward, "toward"},
                                                             {TiltMode::Away, "away"},
                                                             {TiltMode::Vertex, "vertex"}});
struct TiltDesc {
  TiltMode mode = TiltMode::Normal;
  Vec3 direction{0, 0, -1};     // mode direction: a world vector
  std::optional<Vec3> point;    // mode toward/away: a world point (default: the mesh's bounds centre)
  float elevation_deg = 30.0f;  // angle above the tangent plane; 90 = along the normal (§5: 30°)
  float jitter_deg = 0.0f;      // random deviation of the tilt, degrees (see jitter_direction)
  uint64_t seed = 2;
};

// Below this sine of the angle between the field and the normal the tilt rises toward n
// (about 5.7 degrees).
inline constexpr float kTiltFallbackSine = 0.1f;

// The unjittered tilt for a field direction `f` (any length; zero or non-finite means "no
// direction" and gives n) at a point with unit normal `n`, elevation in radians. Unit length.
Vec3 tilt_from_field(const Vec3& f, const Vec3& n, float elevation);

// Rotates unit `t` to a uniformly random direction in the cone of half-angle `jitter` (radians)
// around it, from two uniforms in [0, 1). Unit length.
Vec3 jitter_direction(const Vec3& t, float jitter, float u1, float u2);

// Throws InputError naming `mesh_file` when `desc` cannot apply to `mesh` (mode vertex on a mesh
// without per-vertex tilts).
void check_tilt_desc(const Mesh& mesh, const TiltDesc& desc, const std::string& mesh_file);

// Fills points.tilt for every point from `desc` (see above). `points` must come from
// sample_surface() on `mesh`; check_tilt_desc() must have accepted (mesh, desc).
void compute_tilts(const Mesh& mesh, const TiltDesc& desc, SurfacePoints& points);

// The field direction f of `desc` on `mesh`, before projection (the toward/away point resolved
// once). Holds references: `mesh` must outlive it.
class TiltField {
 public:
  TiltField(const Mesh& mesh, const TiltDesc& desc);
  // f at point i of `points` (not normalised; may be zero).
  Vec3 at(const SurfacePoints& points, size_t i) const;

 private:
  const Mesh& mesh_;
  TiltMode mode_;
  Vec3 direction_, point_;
};

}  // namespace pelt
