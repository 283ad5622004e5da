#pragma once
// Sampling points as a PLY point cloud: one `vertex` element with float properties
// x y z (position), nx ny nz (smooth normal), tx ty tz (unit tilt), in that order. Binary
// little-endian by default (what MeshLab and CloudCompare read fastest), or ASCII. No faces.

#include <pelt/sampling/surface_points.h>

#include <filesystem>
#include <string>

namespace pelt {

enum class PlyEncoding { BinaryLittleEndian, Ascii };

// The whole file as bytes (header and body). `comment` goes into a header comment line (no
// newlines).
std::string encode_points_ply(const SurfacePoints& points, PlyEncoding encoding,
                              const std::string& comment = "");

// Writes encode_points_ply() to `path` atomically (AtomicOutput); refuses to overwrite an input.
void write_points_ply(const std::filesystem::path& path, const SurfacePoints& points, PlyEncoding encoding,
                      const std::string& comment = "");

}  // namespace pelt
