// libFuzzer target: .pbtf files. The two CRC-32s are recomputed over the mutated bytes before
// decoding (half the time), so that mutations reach the checks behind them instead of stopping
// at a checksum mismatch; the other half decodes the bytes as they are.
#include <pelt/btf/pbtf.h>

#include "fuzz.h"

namespace {
void put_u32(std::string& s, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + size_t(i)] = char((v >> (8 * i)) & 0xff);
}
void decode(std::string bytes) {
  if (bytes.size() >= pelt::kPbtfHeaderBytes && (uint8_t(bytes[63]) & 1u)) {
    put_u32(bytes, 48, pelt::crc32_of(bytes.data() + 64, bytes.size() - 64));
    put_u32(bytes, 60, pelt::crc32_of(bytes.data(), 60));
  }
  pelt::decode_pbtf(bytes, "fuzz.pbtf");
}
}  // namespace

PELT_FUZZ_TARGET(decode(bytes))
