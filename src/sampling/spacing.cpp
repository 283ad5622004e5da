#include <pelt/sampling/spacing.h>

#include <pelt/core/parallel.h>
#include <pelt/sampling/surface_points.h>

#include "point_grid.h"

#include <cmath>
#include <limits>

namespace pelt {

std::vector<float> nearest_neighbour_distances(const std::vector<Vec3>& points, float cell) {
  const size_t n = points.size();
  std::vector<float> out(n, std::numeric_limits<float>::infinity());
  if (n < 2) return out;
  const PointGrid grid(points, cell);
  const std::vector<Vec3>& p = grid.sorted();
  const float h = grid.cell();
  parallel_for(n, 1 << 12, [&](size_t b, size_t e) {
    for (size_t s = b; s < e; ++s) {
      float best2 = std::numeric_limits<float>::infinity();
      auto visit = [&](uint32_t o) {
        if (o == s) return;
        const Vec3 d = p[o] - p[s];
        best2 = std::min(best2, glm::dot(d, d));
      };
      // After rings 0..k every unvisited point is at least k cells away: stop once best <= k h.
      // An isolated point whose rings would cover more cells than there are points is compared
      // with every point instead.
      for (int ring = 0; ring <= grid.max_ring(); ++ring) {
        const double cells = std::pow(2.0 * ring + 1.0, 3.0);
        if (cells > 4.0 * double(n)) {
          for (uint32_t o = 0; o < n; ++o) visit(o);
          break;
        }
        grid.for_each_in_ring(p[s], ring, visit);
        const float reach = float(ring) * h;
        if (ring > 0 && best2 <= reach * reach) break;
      }
      out[grid.order()[s]] = std::sqrt(best2);
    }
  });
  return out;
}

SpacingStats spacing_stats(const std::vector<Vec3>& points, double area) {
  SpacingStats st;
  st.count = points.size();
  if (points.size() < 2) return st;
  const float cell = float(std::sqrt(area / double(points.size())));
  const std::vector<float> d = nearest_neighbour_distances(points, cell > 0 ? cell : 1.0f);
  double sum = 0, sum2 = 0;
  st.min = std::numeric_limits<double>::infinity();
  st.max = 0;
  for (float v : d) {
    sum += v;
    sum2 += double(v) * v;
    st.min = std::min(st.min, double(v));
    st.max = std::max(st.max, double(v));
  }
  st.mean = sum / double(d.size());
  st.cv = st.mean > 0 ? std::sqrt(std::max(0.0, sum2 / double(d.size()) - st.mean * st.mean)) / st.mean : 0;
  st.relative_min = st.min / (2.0 * poisson_radius(area, points.size()));
  return st;
}

}  // namespace pelt
