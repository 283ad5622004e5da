#pragma once
// Radiance RGBE (.hdr) images: the common format of equirectangular environment maps. The reader
// takes the header "#?RADIANCE" (or "#?RGBE"), optional variable lines (FORMAT must be
// 32-bit_rle_rgbe; EXPOSURE and others are ignored, as most readers do), a blank line, the
// resolution line "-Y H +X W" (rows top to bottom, the standard orientation; others are refused),
// then H scanlines, each either flat RGBE pixels (with the old (1, 1, 1, n) repeat code) or the
// adaptive run-length encoding (2, 2, W >> 8, W & 255, then each channel as runs). A mantissa m
// with exponent e decodes to (m + 0.5) · 2^(e − 136) (Ward's convention; e = 0 is black).

#include <pelt/core/image.h>

#include <filesystem>
#include <string>

namespace pelt {

// Whether `bytes` start like a Radiance file ("#?").
bool is_hdr_bytes(const std::string& bytes);

// Decodes Radiance bytes into a 3-channel linear float image (row 0 = the top). `name` is used in
// messages only. Throws InputError(name, ...) on a malformed or truncated file, before allocating
// more than the memory limit allows.
Image parse_hdr(const std::string& bytes, const std::string& name);

// Encodes the first three channels (gray: repeated) as run-length RGBE; negative and non-finite
// values are written as 0. Lines narrower than 8 or wider than 32767 pixels are stored flat.
std::string encode_hdr(const Image& image);
// encode_hdr, written atomically.
void write_hdr(const std::filesystem::path& path, const Image& image);

}  // namespace pelt
