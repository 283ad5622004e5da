// libFuzzer target: zip archives as BTF sets come in: the central directory, every entry's data
// (stored or deflate, CRC-checked), and the BTF image name of every entry.
#include <pelt/btf/import.h>
#include <pelt/btf/zip.h>

#include "fuzz.h"

#include <filesystem>

namespace {
void read_all(const std::string& bytes) {
  pelt::ZipReader zip(bytes, "fuzz.zip");
  for (const pelt::ZipEntry& e : zip.entries()) {
    pelt::parse_btf_image_name(std::filesystem::path(e.name).stem().string());
    try {
      zip.read(e);
    } catch (const pelt::InputError&) {
    } catch (const pelt::MemoryLimitError&) {
    }
  }
}
}  // namespace

PELT_FUZZ_TARGET(read_all(bytes))
