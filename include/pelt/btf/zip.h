#pragma once
// A small read-only zip reader for BTF sets published as archives: the central directory (zip64
// too), stored and deflate entries, CRC-32 checked. Entries are read on demand with pread, so an
// archive of thousands of images is never held in memory, and reading is thread-safe.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pelt {

struct ZipEntry {
  std::string name;  // path inside the archive, '/'-separated
  uint64_t compressed_size = 0, size = 0;
  uint64_t local_header_offset = 0;
  uint32_t crc32 = 0;
  uint16_t method = 0;  // 0 stored, 8 deflate
  uint16_t flags = 0;
  bool is_directory() const { return !name.empty() && name.back() == '/'; }
};

class ZipReader {
 public:
  // Opens the archive and reads its central directory; throws InputError naming the file when it
  // is not a zip, damaged, split over several disks, or absurdly large.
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
  void read_directory();
  void pread_exact(void* buf, size_t n, uint64_t offset, const std::string& what) const;
  std::filesystem::path path_;
  int fd_ = -1;
  std::string memory_;  // the archive's bytes when it was given in memory (fd_ < 0)
  uint64_t size_ = 0;
  std::vector<ZipEntry> entries_;
};

}  // namespace pelt
