#pragma once
// Interpolation over a hemisphere of sampled directions (§3, §4.5; docs/design.md, "The BTF").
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
// that edge's two weights, which is still continuous.
//
// Lookups are the BTF pass's hot path (two per shaded pixel block), so a 64 x 64 grid over the
// disc, built once, lists per cell the triangles overlapping it, the one holding the cell's centre
// first (a lookup usually tests one), and the boundary edges that can be nearest to a point of the
// cell (those whose smallest distance to the cell is at most the smallest largest distance of any
// edge), so the clamp tests one or two edges instead of the whole boundary. The GL backend uploads
// the same structure (gl/tables.h).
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

  // The lookup structure (see above), for the GL backend's tables. Barycentric coordinates of
  // triangle t: (b1, b2) = m * (p - origin), b0 = 1 - b1 - b2.
  struct Tri {
    Vec2 origin;
    float m00, m01, m10, m11;
  };
  static constexpr int kGrid = 64;
  float grid_half() const { return grid_half_; }  // the grid covers [-grid_half, grid_half]^2
  const std::vector<Tri>& triangle_records() const { return tri_data_; }
  // The boundary: consecutive hull vertices (or the sorted polyline of collinear samples).
  const std::vector<std::array<uint16_t, 2>>& boundary_edges() const { return edges_; }
  // Per cell (row-major, G * G + 1 starts), the triangle and boundary-edge lists.
  const std::vector<uint32_t>& cell_triangle_starts() const { return cell_start_; }
  const std::vector<uint16_t>& cell_triangles() const { return cell_tris_; }
  const std::vector<uint32_t>& cell_edge_starts() const { return cell_edge_start_; }
  const std::vector<uint16_t>& cell_edges() const { return cell_edges_; }

 private:
  // Construction stages: they fill tris_, tri_data_ (and edges_, edge_data_) and return the
  // per-cell lists (see the .cpp).
  std::vector<std::vector<uint16_t>> file_triangles(const std::vector<glm::dvec2>& p,
                                                    const std::vector<std::array<int, 3>>& tris);
  std::vector<std::vector<uint16_t>> file_boundary(const std::vector<glm::dvec2>& p);

  DirWeights hull_clamp(Vec2 p, int c) const;  // c: cell_of(p)
  bool in_tri(int t, Vec2 p, DirWeights& w) const;
  bool inside_hull(Vec2 p, int c) const;  // c: cell_of(p), >= 0
  int cell_of(Vec2 p) const;              // -1 outside the grid

  std::vector<Vec2> points_;
  std::vector<std::array<uint16_t, 3>> tris_;
  std::vector<Tri> tri_data_;
  std::vector<uint16_t> hull_;  // hull vertices, counter-clockwise (or the sorted line, degenerate)
  bool hull_closed_ = false;    // false when the samples are collinear (a polyline, not a polygon)
  std::vector<std::array<uint16_t, 2>> edges_;
  // Per boundary edge its start a, b - a and |b - a|², as the lookups compute them.
  struct EdgeData {
    Vec2 a, ab;
    float len2;
  };
  std::vector<EdgeData> edge_data_;
  float grid_half_ = 1.0f;
  float cell_scale_ = float(kGrid) / 2.0f;  // kGrid / (2 grid_half_)
  std::vector<uint32_t> cell_start_, cell_edge_start_;
  std::vector<uint16_t> cell_tris_, cell_edges_;
};

}  // namespace pelt
