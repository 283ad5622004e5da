#include <pelt/raster/tiles.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

namespace pelt {

void TileGrid::reset(int width, int height, int tile_size) {
  width_ = width, height_ = height, tile_ = tile_size;
  nx_ = (width + tile_ - 1) / tile_;
  ny_ = (height + tile_ - 1) / tile_;
}

PixelRect TileGrid::tile_rect(int t) const {
  const int tx = t % nx_, ty = t / nx_;
  return {tx * tile_, ty * tile_, std::min(width_, (tx + 1) * tile_), std::min(height_, (ty + 1) * tile_)};
}

void TileGrid::bin_impl(size_t n, const std::vector<PixelRect>& boxes) {
  const size_t tiles = size_t(tile_count());
  constexpr size_t kChunk = 8192;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  // Pass 1: per-chunk counts per tile.
  check_allocation(checked_mul(checked_mul(chunks, tiles), sizeof(uint32_t)), "the tile counts");
  chunk_counts_.assign(chunks * tiles, 0);
  parallel_for(chunks, 1, [&](size_t cb, size_t ce) {
    for (size_t c = cb; c < ce; ++c) {
      uint32_t* counts = chunk_counts_.data() + c * tiles;
      for (size_t i = c * kChunk, e = std::min(n, (c + 1) * kChunk); i < e; ++i) {
        const PixelRect& r = boxes[i];
        if (r.empty()) continue;
        for (int ty = r.y0 / tile_; ty <= (r.y1 - 1) / tile_; ++ty)
          for (int tx = r.x0 / tile_; tx <= (r.x1 - 1) / tile_; ++tx) counts[size_t(ty * nx_ + tx)]++;
      }
    }
  });
  // Prefix sums: tile-major, chunk-minor, so each tile's list is in item order.
  // Entries are indexed with 32 bits: more than 2^32 (huge micropolygons covering many tiles,
  // many times over) is refused instead of wrapping around.
  uint64_t sum = 0;
  for (size_t i = 0; i < chunks * tiles; ++i) sum += chunk_counts_[i];
  check_allocation(checked_mul(size_t(sum), sizeof(uint32_t)), "the tile lists");
  if (sum > std::numeric_limits<uint32_t>::max()) {
    throw InputError("", "the micropolygons cover " + std::to_string(sum) +
                             " tile entries, more than 2^32; use fewer or smaller micropolygons");
  }
  offsets_.assign(tiles + 1, 0);
  uint32_t total = 0;
  for (size_t t = 0; t < tiles; ++t) {
    offsets_[t] = total;
    for (size_t c = 0; c < chunks; ++c) {
      const uint32_t k = chunk_counts_[c * tiles + t];
      chunk_counts_[c * tiles + t] = total;  // becomes the write cursor
      total += k;
    }
  }
  offsets_[tiles] = total;
  items_.resize(total);
  // Pass 2: fill.
  parallel_for(chunks, 1, [&](size_t cb, size_t ce) {
    for (size_t c = cb; c < ce; ++c) {
      uint32_t* cursor = chunk_counts_.data() + c * tiles;
      for (size_t i = c * kChunk, e = std::min(n, (c + 1) * kChunk); i < e; ++i) {
        const PixelRect& r = boxes[i];
        if (r.empty()) continue;
        for (int ty = r.y0 / tile_; ty <= (r.y1 - 1) / tile_; ++ty)
          for (int tx = r.x0 / tile_; tx <= (r.x1 - 1) / tile_; ++tx)
            items_[cursor[size_t(ty * nx_ + tx)]++] = uint32_t(i);
      }
    }
  });
}

}  // namespace pelt
