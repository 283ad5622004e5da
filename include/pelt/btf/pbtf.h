#pragma once
// .pbtf: pelt's compact binary file for a LowPassBtf. Byte layout in docs/pbtf.md: a 64-byte
// versioned header (magic, version, flags, counts, K, sizes, CRC-32 of the header and of the
// payload), the view and light direction tables (θ, φ in degrees, float32), a free-text
// description, then the table in LowPassBtf's memory layout as float16 (the default) or float32.
//
// float16 by default: it halves the file, keeps ~3.3 significant digits (relative step 2^-11,
// finer than the 8-bit sources' 1/255) and covers values up to 65,504, so highlights above 1
// survive; float32 is there for data that needs more (`--precision float`).
//
// Reading validates everything and refuses garbage with an InputError naming the file: wrong
// magic, unsupported version, damaged header, unknown flags, absurd counts (refused before any
// allocation, through check_allocation), truncated or over-long files, checksum mismatches,
// directions out of range or repeated, non-finite values.

#include <pelt/btf/btf.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace pelt {

enum class PbtfPrecision { Half, Float };

inline constexpr uint32_t kPbtfVersion = 1;
inline constexpr size_t kPbtfHeaderBytes = 64;
inline constexpr uint32_t kPbtfMaxDirections = 4096;
inline constexpr uint32_t kPbtfMaxK = 4096;
inline constexpr uint32_t kPbtfMaxDescription = 65536;

// What the header of a file said, for `pelt btf info`.
struct PbtfInfo {
  uint32_t version = 0;
  PbtfPrecision precision = PbtfPrecision::Half;
  size_t file_bytes = 0;
  size_t data_bytes = 0;
};

// The bytes of a .pbtf file. Throws InputError(`name`, ...) when a value does not fit float16
// (|v| > 65504) or is not finite.
std::string encode_pbtf(const LowPassBtf& btf, PbtfPrecision precision, const std::string& name = "<pbtf>");
// Parses and validates .pbtf bytes; `name` appears in messages.
LowPassBtf decode_pbtf(const std::string& bytes, const std::string& name, PbtfInfo* info = nullptr);

// Writes atomically.
void write_pbtf(const std::filesystem::path& path, const LowPassBtf& btf,
                PbtfPrecision precision = PbtfPrecision::Half);
// Reads and validates (the file is registered as an input).
LowPassBtf read_pbtf(const std::filesystem::path& path, PbtfInfo* info = nullptr);

// IEEE 754 binary16 conversions (round to nearest even), exposed for tests.
uint16_t float_to_half(float f);
float half_to_float(uint16_t h);

// CRC-32 (ISO-HDLC, as zip and PNG use).
uint32_t crc32_of(const void* data, size_t size, uint32_t crc = 0);

}  // namespace pelt
