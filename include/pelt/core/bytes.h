#pragma once
// Little-endian reads from byte buffers, for the binary file parsers (PLY, glTF/GLB, .pbtf,
// .tfx, zip, image headers). The caller checks the range; these only assemble the bytes, so they
// are correct on any host byte order and never read unaligned memory.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>

namespace pelt {

inline uint32_t le_u32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
inline uint64_t le_u64(const unsigned char* p) {
  return uint64_t(le_u32(p)) | uint64_t(le_u32(p + 4)) << 32;
}
inline float le_f32(const unsigned char* p) {
  return std::bit_cast<float>(le_u32(p));
}

inline const unsigned char* bytes_at(const std::string& s, size_t at) {
  return reinterpret_cast<const unsigned char*>(s.data()) + at;
}
inline uint32_t le_u32(const std::string& s, size_t at) {
  return le_u32(bytes_at(s, at));
}
inline uint64_t le_u64(const std::string& s, size_t at) {
  return le_u64(bytes_at(s, at));
}
inline float le_f32(const std::string& s, size_t at) {
  return le_f32(bytes_at(s, at));
}

}  // namespace pelt
