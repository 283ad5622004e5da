#pragma once
// What `pelt render` writes for one frame (cmd_render.cpp): the -o image (one multi-layer EXR
// when it is .exr), the --layers folder's files in -o's format, the metadata, the supersampled
// frame brought down to the output size, and the video fed through ffmpeg.

#include <pelt/io/image_layers.h>
#include <pelt/scene/frame_renderer.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pelt::cli {

// A frame rendered at `factor` times the output size in each direction brought down to it: a box
// filter, colours weighted by their alpha (so coverage gains factor^2 levels per threshold
// level), depth the nearest of the block.
void downsample_frame(Frame& f, int factor);

// The files one frame writes: `output`, and in `layers` (when not empty) one file per layer,
// named <layer><suffix><ext> with -o's extension (PNG -o: pattern.png and pattern.exr, btf,
// final, coverage; EXR -o: pattern, btf, final, coverage and depth as EXR).
struct FrameFiles {
  std::filesystem::path output;
  std::filesystem::path layers;  // folder, or empty
  std::string suffix;            // "_0007" in a frame range, "" for a still
  std::vector<std::filesystem::path> all(bool has_pattern, bool has_depth) const;
};

// Writes the frame's files, all or none: when one fails, the ones written before it are removed
// (and the layers folder, when this call made it) and the error is rethrown.
void write_frame(const FrameFiles& files, const Frame& f, ExrPrecision precision, const ImageMetadata& meta);

// A video encoder: ffmpeg reading 8-bit sRGB frames on a pipe, writing `path` atomically (a
// temporary file renamed on finish()). The constructor checks that ffmpeg is on PATH (throws
// InputError naming `path` otherwise) and starts nothing; the first frame starts ffmpeg.
class VideoWriter {
 public:
  VideoWriter(std::filesystem::path path, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  void add(const Image& final);
  void finish();  // waits for ffmpeg; throws InputError when it failed

 private:
  void start(int width, int height);
  std::filesystem::path path_, temp_;
  std::string ffmpeg_;
  double fps_;
  int width_ = 0, height_ = 0;
  FILE* pipe_ = nullptr;
  int pid_ = -1;
};

}  // namespace pelt::cli
