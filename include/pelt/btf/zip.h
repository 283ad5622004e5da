#pragma once
// A read-only zip reader for BTF sets published as archives, on libzip: the central directory
// (zip64 too), stored and deflate entries, CRC-32 checked. Entries are read on demand, so an archive
// of thousands of images is never held in memory, and reading is thread-safe (each thread borrows
// its own libzip handle from a small pool).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace pelt {

struct ZipEntry {
  std::string name;  // path inside the archive, '/'-separated
  uint64_t compressed_size = 0, size = 0;
  uint64_t index = 0;  // position in the central directory
  uint32_t crc32 = 0;
  uint16_t method = 0;  // 0 stored, 8 deflate
  bool encrypted = false;
  bool is_directory() const { return !name.empty() && name.back() == '/'; }
};

class ZipReader {
 public:
  // Opens the archive and reads its central directory; throws InputError naming the file when it
  // is not a zip, damaged, or split over several disks.
  explicit ZipReader(const std::filesystem::path& path);
  // An archive already in memory (a fuzzer's input); `name` appears in messages.
  ZipReader(std::string bytes, const std::string& name);
  ~ZipReader();
  ZipReader(const ZipReader&) = delete;
  ZipReader& operator=(const ZipReader&) = delete;

  const std::vector<ZipEntry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }
  // The entry's uncompressed bytes; throws InputError("ARCHIVE:ENTRY", ...) on an unsupported
  // method, encryption, damaged data or a CRC mismatch. Thread-safe.
  std::string read(const ZipEntry& entry) const;

 private:
  struct Handles;  // the pool of libzip handles (zip.cpp)
  void read_directory();
  std::filesystem::path path_;
  std::string memory_;  // the archive's bytes when it was given in memory
  bool in_memory_ = false;
  std::unique_ptr<Handles> handles_;
  std::vector<ZipEntry> entries_;
};

}  // namespace pelt
