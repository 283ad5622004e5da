#include <pelt/strands/tfx.h>

#include <pelt/core/bytes.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace pelt {

double StrandSet::strand_length(size_t i) const {
  const Vec3* p = strand(i);
  double len = 0;
  for (size_t k = 1; k < points_per_strand; ++k) len += glm::length(DVec3(p[k]) - DVec3(p[k - 1]));
  return len;
}

StrandSet parse_tfx(const std::string& s, const std::string& file) {
  if (s.size() < kTfxHeaderBytes) {
    throw InputError(file, "truncated: " + std::to_string(s.size()) + " bytes, shorter than the " +
                               std::to_string(kTfxHeaderBytes) + "-byte TressFX header");
  }
  StrandSet set;
  set.version = le_f32(s, 0);
  // TressFX 2.x to 4.x write this layout; anything else (or text) is not a .tfx file.
  if (!(set.version >= 2.0f && set.version < 5.0f)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(set.version));
    throw InputError(
        file, std::string("not a TressFX file (version field reads ") + buf + ", expected 2.x to 4.x)");
  }
  const uint32_t strands = le_u32(s, 4), per = le_u32(s, 8), offset = le_u32(s, 144);
  if (strands == 0) throw InputError(file, "the header says the file holds no strands");
  if (per < 2 || per > kTfxMaxPointsPerStrand) {
    throw InputError(file, "absurd point count per strand " + std::to_string(per) + " (expected 2 to " +
                               std::to_string(kTfxMaxPointsPerStrand) + ")");
  }
  if (offset < kTfxHeaderBytes || offset > s.size()) {
    throw InputError(file, "the point positions' offset " + std::to_string(offset) +
                               " lies outside the file's data (" + std::to_string(kTfxHeaderBytes) + " to " +
                               std::to_string(s.size()) + " bytes)");
  }
  const size_t npoints = checked_mul(strands, per);
  const size_t need = checked_mul(npoints, 12);
  const size_t have = s.size() - offset;
  if (need > have) {
    throw InputError(file, std::to_string(strands) + " strands x " + std::to_string(per) + " points need " +
                               std::to_string(need) + " bytes from offset " + std::to_string(offset) +
                               " but the file holds only " + std::to_string(have) +
                               " (truncated, or the counts are wrong)");
  }
  bool other_sections = false;
  for (size_t at = 12; at < kTfxHeaderBytes; at += 4) {
    if (at != 144 && le_u32(s, at) != 0) other_sections = true;
  }
  if (need < have && !other_sections) {
    throw InputError(file, std::to_string(have - need) +
                               " unexpected bytes after the point positions (do the header's counts match "
                               "the data?)");
  }
  check_allocation(checked_mul(npoints, sizeof(Vec3)), "the strands' points");
  set.points_per_strand = per;
  set.points.resize(npoints);
  for (size_t i = 0; i < npoints; ++i) {
    const size_t at = offset + 12 * i;
    const Vec3 p(le_f32(s, at), le_f32(s, at + 4), le_f32(s, at + 8));
    if (!all_finite(p)) {
      throw InputError(file, "strand " + std::to_string(i / per) + ", point " + std::to_string(i % per) +
                                 " has a NaN or infinite coordinate");
    }
    set.points[i] = p;
  }
  set.min = set.max = set.points[0];
  for (const Vec3& p : set.points) set.min = glm::min(set.min, p), set.max = glm::max(set.max, p);
  // Zero length: below what float coordinates of this size resolve (a millionth of the extent).
  const Vec3 e = set.max - set.min;
  const double tiny = 1e-6 * double(std::max({e.x, e.y, e.z}));
  for (size_t i = 0; i < strands; ++i) set.zero_length += set.strand_length(i) <= tiny;
  return set;
}

StrandSet load_tfx(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  return parse_tfx(bytes, path.string());
}

}  // namespace pelt
