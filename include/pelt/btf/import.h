#pragma once
// Import of measured BTF sets as they are published (§3), low-pass filtered as they stream in.
//
// Layouts, recognised from the file names (the directions are read from the names, never assumed):
//  - Bonn UBO2003 / ATRIUM: one image per (light, view) pair, `tl015 pl000 tv030 pv060.jpg` —
//    elevation θ and azimuth φ of the light (tl, pl) and of the view (tv, pv) in integer degrees;
//    fields separated by spaces or underscores; in a folder or a zip archive;
//  - UTIA: per-view folders `tv030_pv060/` holding `tl015_pl000_tv030_pv060.png` (or `.exr`); the
//    folder's view must match the file's.
// Images may be JPEG, PNG or EXR (8-bit files are sRGB-decoded to linear). Other files (no image
// extension, hidden files, `__MACOSX/`) are ignored; an image whose name does not parse is an
// error. The set must be a complete grid: every light direction found with every view direction
// found, each exactly once, all images of one size.
//
// Memory stays bounded: the images are decoded and filtered one at a time per worker thread
// (parallel_for), and only the K x K result of each is kept; a zip is read entry by entry.

#include <pelt/btf/btf.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace pelt {

// The directions a BTF image's file name encodes.
struct BtfImageName {
  HemiDirection light, view;
};
// Parses a file name's stem (no folder, no extension), e.g. "tl015 pl000 tv030 pv060"; nullopt
// with the reason in `why` when it is not one.
std::optional<BtfImageName> parse_btf_image_name(std::string_view stem, std::string* why = nullptr);

struct BtfImportOptions {
  int k = 1;  // texels a side after the low-pass filter
};

// What an import found, for the report `pelt btf import` prints.
struct BtfImportReport {
  std::string layout;     // "UBO2003/ATRIUM" or "UTIA"
  std::string container;  // "folder" or "zip"
  size_t images = 0;
  int views = 0, lights = 0;
  int width = 0, height = 0;  // texels of each source image
  uint64_t stored_bytes = 0;  // the image files as stored (compressed)
  uint64_t raw_bytes = 0;     // images x width x height x 3 bytes: the set as 8-bit RGB
  size_t ignored_files = 0;   // files skipped as not images
};

// Imports a folder or a .zip archive. Throws InputError naming the set or the offending image:
// bad names, duplicates, missing images (some named), unreadable images, mismatched sizes, K
// larger than the images.
LowPassBtf import_btf(const std::filesystem::path& source, const BtfImportOptions& options,
                      BtfImportReport* report = nullptr);

}  // namespace pelt
