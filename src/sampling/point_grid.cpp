#include "point_grid.h"

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/rng.h>

#include <algorithm>
#include <bit>
#include <limits>

namespace pelt {

PointGrid::PointGrid(const std::vector<Vec3>& points, float cell) {
  PELT_CHECK(points.size() < std::numeric_limits<uint32_t>::max()) << points.size() << " points";
  PELT_CHECK(cell > 0 && std::isfinite(cell)) << "cell " << cell;
  const size_t n = points.size();
  Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const Vec3& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  if (n == 0) lo = hi = Vec3(0);
  const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  constexpr float kMaxCells = float(1 << 20);
  cell_ = std::max(cell, extent / kMaxCells);
  if (!(cell_ > 0)) cell_ = 1;  // all points coincide
  inv_cell_ = 1.0f / cell_;
  origin_ = lo;
  dims_ = glm::max(glm::ivec3(glm::floor((hi - lo) * inv_cell_)) + 1, glm::ivec3(1));
  max_ring_ = std::max({dims_.x, dims_.y, dims_.z});

  check_allocation(checked_mul(n, 32 + sizeof(uint32_t) + sizeof(Vec3) + 2 * sizeof(Entry)), "point grid");
  struct Keyed {
    uint64_t key;
    uint32_t index;
  };
  std::vector<Keyed> items(n), tmp(n);
  parallel_for(n, 1 << 16, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) items[i] = Keyed{key_of(cell_of(points[i])), uint32_t(i)};
  });

  // LSD radix sort by key, 11 bits a pass, stable: equal keys keep index order.
  const int bits = std::max(1, 3 * int(std::bit_width(uint64_t(std::max({dims_.x, dims_.y, dims_.z}) - 1))));
  constexpr int kDigit = 11;
  constexpr uint64_t kMask = (uint64_t(1) << kDigit) - 1;
  for (int shift = 0; shift < bits; shift += kDigit) {
    std::vector<size_t> count(size_t(kMask) + 2, 0);
    for (size_t i = 0; i < n; ++i) ++count[((items[i].key >> shift) & kMask) + 1];
    for (size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (size_t i = 0; i < n; ++i) tmp[count[(items[i].key >> shift) & kMask]++] = items[i];
    items.swap(tmp);
  }
  tmp = {};
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) order_[i] = items[i].index;

  sorted_.resize(n);
  parallel_for(n, 1 << 16, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) sorted_[i] = points[order_[i]];
  });

  size_t unique = 0;
  for (size_t i = 0; i < n; ++i) unique += (i == 0 || items[i].key != items[i - 1].key);
  const size_t capacity = std::bit_ceil(std::max<size_t>(2 * unique, 16));
  table_.assign(capacity, Entry{kEmpty, 0, 0});
  mask_ = capacity - 1;
  for (size_t i = 0; i < n;) {
    const uint64_t k = items[i].key;
    size_t j = i + 1;
    while (j < n && items[j].key == k) ++j;
    uint64_t h = mix64(k) & mask_;
    while (table_[h].key != kEmpty) h = (h + 1) & mask_;
    table_[h] = Entry{k, uint32_t(i), uint32_t(j)};
    i = j;
  }
}

bool PointGrid::range(const glm::ivec3& c, uint32_t& begin, uint32_t& end) const {
  if (c.x < 0 || c.y < 0 || c.z < 0 || c.x >= dims_.x || c.y >= dims_.y || c.z >= dims_.z) return false;
  const uint64_t k = key_of(c);
  for (uint64_t h = mix64(k) & mask_;; h = (h + 1) & mask_) {
    const Entry& e = table_[h];
    if (e.key == k) {
      begin = e.begin, end = e.end;
      return true;
    }
    if (e.key == kEmpty) return false;
  }
}

}  // namespace pelt
