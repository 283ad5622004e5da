#pragma once
// Production outputs: several images (layers) of one frame in one multi-layer OpenEXR file, as
// compositors (Nuke, Blender) read them (channels named layer.channel, the main image's plain
// R, G, B, A), in half or float; and text metadata (the scene, pelt's version, timings) as EXR
// string attributes and PNG text chunks, with the readers that get them back.

#include <pelt/core/image.h>
#include <pelt/core/names.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace pelt {

// Key, value pairs, in order. Keys are 1 to 79 printable ASCII characters (PNG's rule).
using ImageMetadata = std::vector<std::pair<std::string, std::string>>;

enum class ExrPrecision { Half, Float };
inline constexpr auto kExrPrecisionNames =
    name_table<ExrPrecision>({{ExrPrecision::Half, "half"}, {ExrPrecision::Float, "float"}});

// One layer: its image and a channel name for each of the image's channels, full names
// ("R", "pattern.R", "depth.Z").
struct ExrLayer {
  const Image* image = nullptr;
  std::vector<std::string> channels;
  bool always_float = false;  // float even when the file is half (ids: half holds integers only to 2048)
};

// Writes every layer into one scan-line EXR (ZIP compressed), atomically; all layers have one
// size. Metadata become string attributes. Throws InputError naming the file.
void write_exr_layers(const std::filesystem::path& path, const std::vector<ExrLayer>& layers,
                      ExrPrecision precision, const ImageMetadata& metadata = {});

// The channel names of an EXR file (sorted, as the file stores them) and one channel's pixels
// as a 1-channel image; its string attributes. Throw InputError naming the file.
std::vector<std::string> read_exr_channel_names(const std::filesystem::path& path);
Image read_exr_channel(const std::filesystem::path& path, const std::string& channel);
ImageMetadata read_exr_metadata(const std::filesystem::path& path);
// Whether the channel is stored as half (else float or uint).
bool exr_channel_is_half(const std::filesystem::path& path, const std::string& channel);

// write_image (io/image_io.h) with metadata (PNG text chunks, EXR attributes) and, for EXR, the
// precision.
void write_image(const std::filesystem::path& path, const Image& image, ExrPrecision precision,
                 const ImageMetadata& metadata);

// PNG bytes (from an encoder) with a tEXt chunk (iTXt when the value is not ASCII) per entry
// inserted after the header chunk. Throws InputError (named `name`) for a bad key.
std::string png_with_text(const std::string& png, const ImageMetadata& metadata, const std::string& name);
// The tEXt and iTXt (uncompressed) entries of a PNG file.
ImageMetadata read_png_text(const std::filesystem::path& path);

}  // namespace pelt
