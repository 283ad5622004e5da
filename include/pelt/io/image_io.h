#pragma once
// Image files: PNG, JPEG (8-bit, sRGB-encoded), OpenEXR (linear half/float) and Radiance .hdr
// (linear RGBE, io/hdr.h) in; PNG (8-bit sRGB
// with alpha) and EXR (linear float with alpha) out. In memory always linear float.

#include <pelt/core/image.h>

#include <filesystem>
#include <string>

namespace pelt {

// Reads PNG, JPEG, EXR or Radiance .hdr into linear float with the file's channels kept (1..4); 8-bit data is
// decoded through the sRGB transfer, except the alpha channel, which is linear coverage.
// 16-bit PNGs are read as 16-bit. Throws InputError naming the file on any problem.
Image read_image(const std::filesystem::path& path);

// Like read_image, but for data images (mattes, masks): 8-bit values are mapped linearly to [0,1]
// without the sRGB transfer.
Image read_image_data(const std::filesystem::path& path);

// Decodes PNG, JPEG or EXR bytes already in memory (e.g. a zip entry) like read_image; `name` is
// used in messages only and is not registered as an input.
Image decode_image(const std::string& bytes, const std::filesystem::path& name);

// Writes an image by extension (.png or .exr), atomically. PNG: linear -> 8-bit sRGB, alpha
// linear; EXR: 32-bit float RGBA (gray expands to RGB).
void write_image(const std::filesystem::path& path, const Image& image);
void write_png(const std::filesystem::path& path, const Image& image);
void write_exr(const std::filesystem::path& path, const Image& image);

// Writes 8-bit data without the sRGB transfer (value * 255), e.g. a matte.
void write_png_data(const std::filesystem::path& path, const Image& image);

}  // namespace pelt
