#include <pelt/btf/zip.h>

#include <pelt/btf/pbtf.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>
#include <pelt/io/atomic_file.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace pelt {
namespace {

constexpr uint32_t kEocdSig = 0x06054b50, kZip64EocdSig = 0x06064b50, kZip64LocSig = 0x07064b50;
constexpr uint32_t kCentralSig = 0x02014b50, kLocalSig = 0x04034b50;
constexpr uint64_t kMaxEntries = 1000000;
constexpr uint64_t kMaxEntryBytes = uint64_t(1) << 30;  // 1 GiB: far above any BTF image

uint16_t u16(const unsigned char* p) {
  return uint16_t(p[0] | (p[1] << 8));
}
uint32_t u32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t u64(const unsigned char* p) {
  return uint64_t(u32(p)) | uint64_t(u32(p + 4)) << 32;
}

}  // namespace

ZipReader::ZipReader(const std::filesystem::path& path) : path_(path) {
  const std::string file = path.string();
  require_regular_file(path);
  fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(file, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw InputError(file, std::string("cannot stat: ") + std::strerror(errno));
  size_ = uint64_t(st.st_size);
  note_input(path);
  read_directory();
}

ZipReader::ZipReader(std::string bytes, const std::string& name) : path_(name), memory_(std::move(bytes)) {
  size_ = memory_.size();
  read_directory();
}

void ZipReader::read_directory() {
  const std::string file = path_.string();
  if (size_ < 22)
    throw InputError(file, "not a zip archive (too short for an end-of-central-directory record)");
  // The end-of-central-directory record sits in the last 22 + up to 65,535 comment bytes.
  const uint64_t tail = std::min<uint64_t>(size_, 22 + 65535);
  std::vector<unsigned char> t(tail);
  pread_exact(t.data(), tail, size_ - tail, "the end of the archive");
  int64_t at = -1;
  for (int64_t i = int64_t(tail) - 22; i >= 0; --i) {
    if (u32(&t[size_t(i)]) == kEocdSig && uint64_t(i) + 22 + u16(&t[size_t(i) + 20]) <= tail) {
      at = i;
      break;
    }
  }
  if (at < 0) throw InputError(file, "not a zip archive (no end-of-central-directory record)");
  const unsigned char* e = &t[size_t(at)];
  const uint64_t eocd_pos = size_ - tail + uint64_t(at);
  uint64_t count = u16(e + 10), cd_size = u32(e + 12), cd_offset = u32(e + 16);
  if (u16(e + 4) != 0 || u16(e + 6) != 0 || u16(e + 8) != u16(e + 10)) {
    throw InputError(file, "zip archives split over several disks are not supported");
  }
  if (count == 0xffff || cd_size == 0xffffffffu || cd_offset == 0xffffffffu) {
    // zip64: a locator just before the record points at the zip64 end-of-central-directory.
    if (eocd_pos < 20) throw InputError(file, "damaged zip64 archive (no zip64 locator)");
    unsigned char loc[20];
    pread_exact(loc, 20, eocd_pos - 20, "the zip64 locator");
    if (u32(loc) != kZip64LocSig) throw InputError(file, "damaged zip64 archive (no zip64 locator)");
    const uint64_t z = u64(loc + 8);
    unsigned char r[56];
    if (z > size_ - 56) throw InputError(file, "damaged zip64 archive (locator points outside the file)");
    pread_exact(r, 56, z, "the zip64 end-of-central-directory record");
    if (u32(r) != kZip64EocdSig)
      throw InputError(file, "damaged zip64 archive (bad end-of-central-directory record)");
    count = u64(r + 32), cd_size = u64(r + 40), cd_offset = u64(r + 48);
  }
  if (count > kMaxEntries)
    throw InputError(file, "absurd entry count " + std::to_string(count) + " in the zip directory");
  if (cd_offset > size_ || cd_size > size_ - cd_offset) {
    throw InputError(file, "damaged zip archive (central directory outside the file)");
  }
  try {
    check_allocation(cd_size, "the zip central directory");
  } catch (const MemoryLimitError& err) {
    throw InputError(file, err.what());
  }
  std::vector<unsigned char> cd(cd_size);
  pread_exact(cd.data(), cd_size, cd_offset, "the central directory");
  size_t p = 0;
  for (uint64_t i = 0; i < count; ++i) {
    if (p + 46 > cd.size() || u32(&cd[p]) != kCentralSig) {
      throw InputError(
          file, "damaged zip archive (central directory entry " + std::to_string(i) + " is malformed)");
    }
    const unsigned char* c = &cd[p];
    ZipEntry en;
    en.flags = u16(c + 8);
    en.method = u16(c + 10);
    en.crc32 = u32(c + 16);
    en.compressed_size = u32(c + 20);
    en.size = u32(c + 24);
    const size_t nlen = u16(c + 28), xlen = u16(c + 30), clen = u16(c + 32);
    en.local_header_offset = u32(c + 42);
    if (p + 46 + nlen + xlen + clen > cd.size()) {
      throw InputError(file,
                       "damaged zip archive (central directory entry " + std::to_string(i) + " overruns it)");
    }
    en.name.assign(reinterpret_cast<const char*>(c + 46), nlen);
    // zip64 extra field: the 64-bit values of whichever fields were saturated, in this order.
    for (size_t x = 0; x + 4 <= xlen;) {
      const unsigned char* f = c + 46 + nlen + x;
      const size_t id = u16(f), len = u16(f + 2);
      if (x + 4 + len > xlen) break;
      if (id == 0x0001) {
        size_t q = 4;
        auto take = [&](uint64_t& v) {
          if (v == 0xffffffffu && q + 8 <= 4 + len) v = u64(f + q), q += 8;
        };
        take(en.size);
        take(en.compressed_size);
        take(en.local_header_offset);
      }
      x += 4 + len;
    }
    p += 46 + nlen + xlen + clen;
    entries_.push_back(std::move(en));
  }
}

ZipReader::~ZipReader() {
  if (fd_ >= 0) ::close(fd_);
}

void ZipReader::pread_exact(void* buf, size_t n, uint64_t offset, const std::string& what) const {
  auto* out = static_cast<char*>(buf);
  if (n == 0) return;
  if (fd_ < 0) {
    if (offset > memory_.size() || n > memory_.size() - offset)
      throw InputError(path_.string(), "cannot read " + what + ": truncated");
    std::memcpy(out, memory_.data() + offset, n);
    return;
  }
  while (n > 0) {
    const ssize_t r = ::pread(fd_, out, n, off_t(offset));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      throw InputError(
          path_.string(),
          "cannot read " + what + (r < 0 ? std::string(": ") + std::strerror(errno) : ": truncated"));
    }
    out += r, n -= size_t(r), offset += uint64_t(r);
  }
}

std::string ZipReader::read(const ZipEntry& en) const {
  const std::string name = path_.string() + ":" + printable(en.name);
  if (en.flags & 1u) throw InputError(name, "encrypted zip entries are not supported");
  if (en.method != 0 && en.method != 8) {
    throw InputError(name, "zip compression method " + std::to_string(en.method) +
                               " is not supported (only stored and deflate)");
  }
  if (en.size > kMaxEntryBytes || en.compressed_size > kMaxEntryBytes) {
    throw InputError(name,
                     "absurd entry size " + std::to_string(std::max(en.size, en.compressed_size)) + " bytes");
  }
  try {
    check_allocation(en.size + en.compressed_size, "a zip entry");
  } catch (const MemoryLimitError& err) {
    throw InputError(name, err.what());
  }
  unsigned char lh[30];
  if (en.local_header_offset > size_ || size_ - en.local_header_offset < 30) {
    throw InputError(name, "damaged zip entry (local header outside the archive)");
  }
  pread_exact(lh, 30, en.local_header_offset, "the local header of " + quote_bytes(en.name, 200));
  if (u32(lh) != kLocalSig) throw InputError(name, "damaged zip entry (bad local header signature)");
  const uint64_t data = en.local_header_offset + 30 + u16(lh + 26) + u16(lh + 28);
  if (data > size_ || en.compressed_size > size_ - data)
    throw InputError(name, "damaged zip entry (data runs past the end)");
  std::string packed(en.compressed_size, '\0');
  pread_exact(packed.data(), packed.size(), data, quote_bytes(en.name, 200));
  std::string out;
  if (en.method == 0) {
    if (en.compressed_size != en.size) throw InputError(name, "damaged stored zip entry (sizes disagree)");
    out = std::move(packed);
  } else {
    out.assign(en.size, '\0');
    z_stream z{};
    if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw InputError(name, "cannot start inflating");
    z.next_in = reinterpret_cast<Bytef*>(packed.data());
    z.avail_in = uInt(packed.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    const int rc = inflate(&z, Z_FINISH);
    const uint64_t produced = z.total_out;
    const std::string why = rc == Z_STREAM_END ? "wrong size" : z.msg ? z.msg : "inflate failed";
    inflateEnd(&z);
    if (rc != Z_STREAM_END || produced != en.size)
      throw InputError(name, "damaged deflate data (" + why + ")");
  }
  const uint32_t crc = crc32_of(out.data(), out.size());
  if (crc != en.crc32) throw InputError(name, "CRC-32 mismatch: the entry is damaged");
  return out;
}

}  // namespace pelt
