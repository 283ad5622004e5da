#pragma once
// Interpolation over a hemisphere of sampled directions (§3, §4.5; NOTES.md "BTF").
//
// The sample directions (z up, the local frame's normal) are projected to the unit disc with the
// equal-angle (azimuthal equidistant) map
//     p = (θ / 90°) · (cos φ, sin φ),
// which keeps the UBO2003 elevation rings (0°, 15°, ..., 75°) evenly spaced, and the projected
// points are Delaunay-triangulated (a sweep triangulation of their convex hull made Delaunay by
// Lawson edge flips). A query direction is projected the same way; its weights are the barycentric
// coordinates of the triangle holding it, so they are exact at the samples (weight 1 on that
// sample), continuous, non-negative and sum to 1 — the interpolated value always lies within the
// range of the samples. A query outside the hull of the samples (the band between the highest
// sampled elevation and the horizon) is clamped to the nearest point of the hull boundary and gets
// that edge's two weights, which is still continuous. A small grid over the disc, built once, lists
// the triangles overlapping each cell, so a lookup tests only a few triangles.
//
// Degenerate sets work too: one direction gives weight 1 on it everywhere; directions on one line
// of the disc interpolate along that line.

#include <pelt/core/math.h>

#include <array>
#include <cstdint>
#include <vector>

namespace pelt {

// At most three (sample index, weight) pairs; the weights are >= 0. Fixed size: no allocation.
struct DirWeights {
  int count = 0;
  uint16_t index[3] = {0, 0, 0};
  float weight[3] = {0, 0, 0};
  // Sum of the weights (1 for a direction inside the sampled range; less where a caller faded it).
  float total() const {
    float s = 0;
    for (int i = 0; i < count; ++i) s += weight[i];
    return s;
  }
};

// A direction of the local frame as elevation θ from the normal and azimuth φ from the x axis
// (the tilt direction), in degrees, with its unit vector.
struct HemiDirection {
  float theta_deg = 0, phi_deg = 0;
  Vec3 vector() const;
};

// The unit vector at (θ, φ) in degrees.
Vec3 direction_from_angles(float theta_deg, float phi_deg);
// The equal-angle disc projection of a direction (any length > 0; z < 0 maps outside radius 1).
Vec2 disc_point(const Vec3& dir);

class HemisphereInterpolator {
 public:
  HemisphereInterpolator() = default;
  // Builds the triangulation and lookup grid. Directions must be distinct (PELT_CHECK), at most
  // 65,535 of them, with θ in [0°, 90°].
  explicit HemisphereInterpolator(const std::vector<HemiDirection>& dirs);

  size_t size() const { return points_.size(); }
  // Weights of the sample directions for `dir` (a non-zero vector, need not be unit, z >= 0 is
  // the sampled hemisphere; the caller decides what z < 0 means). Allocation-free.
  DirWeights weights(const Vec3& dir) const;
  // The same for a point already projected to the disc.
  DirWeights weights_at(Vec2 p) const;

  // The triangulation, for tests and pictures: index triples, counter-clockwise in the disc.
  const std::vector<std::array<uint16_t, 3>>& triangles() const { return tris_; }
  const std::vector<Vec2>& points() const { return points_; }

 private:
  struct Tri {
    // Barycentric coordinates: (b1, b2) = m * (p - origin), b0 = 1 - b1 - b2.
    Vec2 origin;
    float m00, m01, m10, m11;
  };
  DirWeights hull_clamp(Vec2 p) const;
  bool in_tri(int t, Vec2 p, DirWeights& w) const;

  std::vector<Vec2> points_;
  std::vector<std::array<uint16_t, 3>> tris_;
  std::vector<Tri> tri_data_;
  std::vector<uint16_t> hull_;  // hull vertices, counter-clockwise (or the sorted line, degenerate)
  bool hull_closed_ = false;    // false when the samples are collinear (a polyline, not a polygon)
  // Lookup grid over [-g, g]^2: cell c lists triangles cell_tris_[cell_start_[c] .. cell_start_[c+1]).
  static constexpr int kGrid = 24;
  float grid_half_ = 1.0f;
  std::vector<uint32_t> cell_start_;
  std::vector<uint16_t> cell_tris_;
};

}  // namespace pelt
