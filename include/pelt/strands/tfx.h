#pragma once
// TressFX strand files (.tfx, AMD TressFX 3.x), as data/strands/bear.tfx stores them: little-endian;
// float32 version at byte 0 (3.0), uint32 strand count at byte 4, uint32 points per strand at byte
// 8, uint32 byte offset of the point positions at byte 144 (the 148-byte header's other fields are
// offsets of optional sections, 0 when absent); from that offset, float32 x, y, z per point, strand
// after strand, every strand with the same number of points.
//
// Reading validates everything before allocating: the version, the counts against the file's
// size (a count the file cannot hold is refused), the offset inside the file, no trailing bytes
// unless the header names other sections, finite coordinates. Strands of zero length (at most a
// millionth of the set's largest extent: the points coincide as far as float coordinates tell)
// are kept and counted.

#include <pelt/core/math.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace pelt {

struct StrandSet {
  float version = 0.0f;
  size_t points_per_strand = 0;
  std::vector<Vec3> points;   // strand after strand, root first
  size_t zero_length = 0;     // strands of length 0 (see above)
  Vec3 min{0.0f}, max{0.0f};  // bounds of all points

  size_t strand_count() const { return points_per_strand ? points.size() / points_per_strand : 0; }
  const Vec3* strand(size_t i) const { return points.data() + i * points_per_strand; }
  // Sum of the segment lengths of strand i.
  double strand_length(size_t i) const;
};

inline constexpr size_t kTfxHeaderBytes = 148;
inline constexpr size_t kTfxMaxPointsPerStrand = 4096;

// Parses .tfx bytes; `file` names them in messages (InputError(file, ...)).
StrandSet parse_tfx(const std::string& bytes, const std::string& file);
// Reads a .tfx file (registered as an input).
StrandSet load_tfx(const std::filesystem::path& path);

}  // namespace pelt
