#pragma once
// A uniform grid over a point set for fixed-radius and nearest-neighbour queries. Points are
// sorted by cell (an LSD radix sort on the cell's Morton code, stable, so ties keep index order and the
// result never depends on threads); each occupied cell maps, through an open-addressing hash
// table, to its range of slots in the sorted order. Queries hand out slots: sorted()[slot] is the
// point, order()[slot] its index in the input.

#include <pelt/core/math.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace pelt {

class PointGrid {
 public:
  // `cell` is the cell edge; it is raised where needed to keep at most 2^20 cells per axis.
  PointGrid(const std::vector<Vec3>& points, float cell);

  float cell() const { return cell_; }
  const std::vector<Vec3>& sorted() const { return sorted_; }
  const std::vector<uint32_t>& order() const { return order_; }

  // Calls fn(slot) for every point in the cells at Chebyshev cell distance exactly `ring` from
  // the cell of `p` (ring 0: p's own cell), in a fixed order.
  template <class F>
  void for_each_in_ring(const Vec3& p, int ring, F&& fn) const {
    const glm::ivec3 c = cell_of(p);
    for (int dz = -ring; dz <= ring; ++dz)
      for (int dy = -ring; dy <= ring; ++dy)
        for (int dx = -ring; dx <= ring; ++dx) {
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
          uint32_t b, e;
          if (!range(c + glm::ivec3(dx, dy, dz), b, e)) continue;
          for (uint32_t s = b; s < e; ++s) fn(s);
        }
  }
  // Calls fn(slot) for every point in the 3x3x3 cells around `p` (all points within `cell` of p,
  // and some farther ones).
  template <class F>
  void for_each_near(const Vec3& p, F&& fn) const {
    for (int ring = 0; ring <= 1; ++ring) for_each_in_ring(p, ring, fn);
  }
  // The slot ranges of the occupied cells among the 3x3x3 around cell `c` (at most 27), in a
  // fixed order; returns how many were written to `out`.
  int ranges_near(const glm::ivec3& c, uint32_t (*out)[2]) const {
    int k = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (range(c + glm::ivec3(dx, dy, dz), out[k][0], out[k][1])) ++k;
    return k;
  }
  // Largest ring that can hold any point (the grid's extent in cells).
  int max_ring() const { return max_ring_; }

  glm::ivec3 cell_of(const Vec3& p) const {
    const Vec3 q = (p - origin_) * inv_cell_;
    return glm::clamp(glm::ivec3(glm::floor(q)), glm::ivec3(0), dims_ - 1);
  }

 private:
  struct Entry {
    uint64_t key;
    uint32_t begin, end;
  };
  static constexpr uint64_t kEmpty = ~uint64_t(0);
  // Morton (Z-order) code of a cell: sorting by it keeps nearby cells near each other in memory.
  static uint64_t spread_bits(uint64_t v) {  // 21 bits -> every third of 63
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  }
  static uint64_t key_of(const glm::ivec3& c) {
    return spread_bits(uint64_t(c.x)) | spread_bits(uint64_t(c.y)) << 1 | spread_bits(uint64_t(c.z)) << 2;
  }
  bool range(const glm::ivec3& c, uint32_t& begin, uint32_t& end) const;

  Vec3 origin_{0};
  float cell_ = 1, inv_cell_ = 1;
  glm::ivec3 dims_{1};
  int max_ring_ = 0;
  std::vector<Vec3> sorted_;
  std::vector<uint32_t> order_;
  std::vector<Entry> table_;
  uint64_t mask_ = 0;
};

}  // namespace pelt
