#pragma once
// Nearest-neighbour spacing of a point set: how evenly sampling points cover a surface. Used by the
// tests, `pelt sample --stats` and docs/sampling.md to compare the random and blue-noise samplers.

#include <pelt/core/math.h>

#include <cstddef>
#include <vector>

namespace pelt {

// Exact Euclidean distance from each point to its nearest other point (0 for coincident points;
// +inf for a single point). `cell` is the grid cell used for the search, ideally near the typical
// spacing (sqrt(area / count) for points on a surface of that area); it affects speed only.
std::vector<float> nearest_neighbour_distances(const std::vector<Vec3>& points, float cell);

struct SpacingStats {
  size_t count = 0;
  double min = 0, mean = 0, max = 0;
  double cv = 0;            // coefficient of variation: standard deviation / mean
  double relative_min = 0;  // min / (2 r_max), r_max = poisson_radius(area, count): 1 = hexagonal packing
};

// Nearest-neighbour statistics of points on a surface of `area`.
SpacingStats spacing_stats(const std::vector<Vec3>& points, double area);

}  // namespace pelt
