#pragma once
// Screen-space binning: the viewport is cut into square tiles; each item (a triangle or quad with
// a pixel bounding box) is listed in every tile its box touches. Tiles are then processed in
// parallel, each by one thread, so per-tile buffers need no locks. The lists keep item order, and
// the binning is identical on any thread count.

#include <pelt/raster/rasterizer.h>

#include <cstdint>
#include <vector>

namespace pelt {

class TileGrid {
 public:
  void reset(int width, int height, int tile_size);
  int tile_size() const { return tile_; }
  int tiles_x() const { return nx_; }
  int tiles_y() const { return ny_; }
  int tile_count() const { return nx_ * ny_; }
  PixelRect tile_rect(int tile) const;

  // Bins items 0..n-1 given their pixel boxes (box(i) -> PixelRect), in parallel.
  template <class BoxFn>
  void bin(size_t n, BoxFn&& box);

  // Items of one tile, in increasing index order.
  const uint32_t* begin(int tile) const { return items_.data() + offsets_[size_t(tile)]; }
  const uint32_t* end(int tile) const { return items_.data() + offsets_[size_t(tile) + 1]; }
  size_t total_entries() const { return items_.size(); }

 private:
  void bin_impl(size_t n, const std::vector<PixelRect>& boxes);
  int width_ = 0, height_ = 0, tile_ = 64, nx_ = 0, ny_ = 0;
  std::vector<uint32_t> offsets_;  // tile_count + 1
  std::vector<uint32_t> items_;
  std::vector<PixelRect> boxes_;
  std::vector<uint32_t> chunk_counts_;
};

template <class BoxFn>
void TileGrid::bin(size_t n, BoxFn&& box) {
  boxes_.resize(n);
  for (size_t i = 0; i < n; ++i) boxes_[i] = box(i);
  bin_impl(n, boxes_);
}

}  // namespace pelt
