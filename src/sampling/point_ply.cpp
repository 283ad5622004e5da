#include <pelt/sampling/point_ply.h>

#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace pelt {

std::string encode_points_ply(const SurfacePoints& points, PlyEncoding encoding, const std::string& comment) {
  std::string header = "ply\nformat ";
  header += encoding == PlyEncoding::Ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
  if (!comment.empty()) {
    std::string c = comment;
    for (char& ch : c)
      if (ch == '\n' || ch == '\r') ch = ' ';
    header += "comment " + c + "\n";
  }
  header += "element vertex " + std::to_string(points.size()) + "\n";
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "tx", "ty", "tz"})
    header += std::string("property float ") + name + "\n";
  header += "end_header\n";

  const size_t n = points.size();
  std::string out = header;
  if (encoding == PlyEncoding::BinaryLittleEndian) {
    constexpr size_t kRecord = 9 * sizeof(float);
    check_allocation(checked_mul(n, kRecord), "PLY output");
    out.resize(header.size() + n * kRecord);
    char* dst = out.data() + header.size();
    for (size_t i = 0; i < n; ++i) {
      float rec[9];
      const Vec3* src[3] = {&points.position[i], &points.normal[i], &points.tilt[i]};
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) rec[3 * a + c] = (*src[a])[c];
      if constexpr (std::endian::native == std::endian::big) {
        for (float& f : rec) f = std::bit_cast<float>(__builtin_bswap32(std::bit_cast<uint32_t>(f)));
      }
      std::memcpy(dst + i * kRecord, rec, kRecord);
    }
  } else {
    check_allocation(checked_mul(n, 9 * 16), "PLY output");
    out.reserve(header.size() + n * 9 * 12);
    char buf[320];
    for (size_t i = 0; i < n; ++i) {
      const Vec3 &p = points.position[i], &nn = points.normal[i], &t = points.tilt[i];
      // %.9g round-trips every float exactly.
      const int len = std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.x,
                                    p.y, p.z, nn.x, nn.y, nn.z, t.x, t.y, t.z);
      out.append(buf, size_t(len));
    }
  }
  return out;
}

void write_points_ply(const std::filesystem::path& path, const SurfacePoints& points, PlyEncoding encoding,
                      const std::string& comment) {
  write_file_atomic(path, encode_points_ply(points, encoding, comment));
}

}  // namespace pelt
