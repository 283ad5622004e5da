#include <pelt/btf/zip.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>
#include <pelt/io/atomic_file.h>

#include <zip.h>

#include <algorithm>
#include <mutex>

namespace pelt {
namespace {

constexpr uint64_t kMaxEntryBytes = uint64_t(1) << 30;  // 1 GiB: far above any BTF image

// A libzip error in the words of pelt's messages (the tests in tests/bad_inputs hold them), for
// the archive's directory or (`entry`) for reading one entry.
std::string describe(zip_error_t* err, bool entry = false) {
  const std::string lib = zip_error_strerror(err);
  switch (zip_error_code_zip(err)) {
    case ZIP_ER_NOZIP:
      return "not a zip archive (no end-of-central-directory record)";
    case ZIP_ER_MULTIDISK:
      return "zip archives split over several disks are not supported";
    case ZIP_ER_CRC:
      return "CRC-32 mismatch: the entry is damaged";
    case ZIP_ER_INCONS:
      // libzip 1.7 does not say which check failed: the directory outside the file, an entry
      // count it does not hold, a malformed entry; for an entry, its data against its sizes.
      return entry ? "damaged zip entry (inconsistent with the central directory)"
                   : "damaged zip archive (inconsistent central directory)";
    case ZIP_ER_EOF:
      return "damaged zip archive (truncated)";
    case ZIP_ER_INVAL:
      // What libzip 1.7 reports when an entry's offsets or sizes reach outside the archive.
      return "damaged zip entry (its local header or data lies outside the archive)";
    case ZIP_ER_ZLIB:
    case ZIP_ER_COMPRESSED_DATA:
      return "damaged compressed data (" + lib + ")";
    case ZIP_ER_COMPNOTSUPP:
      return "the entry's compression method is not supported";
    case ZIP_ER_ENCRNOTSUPP:
    case ZIP_ER_NOPASSWD:
      return "encrypted zip entries are not supported";
    case ZIP_ER_MEMORY:
      return "out of memory reading the zip archive";
    case ZIP_ER_OPEN:
    case ZIP_ER_READ:
    case ZIP_ER_SEEK:
    case ZIP_ER_TELL:
      return "cannot read the archive (" + lib + ")";
    default:
      return "damaged zip archive (" + lib + ")";
  }
}

// One libzip handle on the archive: a file by path, or bytes that outlive the handle. Not
// ZIP_CHECKCONS: it refuses an archive whose local headers differ from the central directory in
// any field (a date, a version), and names a bad local signature "not a zip archive"; what the
// data depends on is checked anyway (offsets inside the archive, every entry's size and CRC-32).
zip_t* open_handle(const std::string& file, const std::string* memory) {
  const int flags = ZIP_RDONLY;
  zip_error_t err;
  zip_error_init(&err);
  zip_t* z = nullptr;
  if (memory) {
    zip_source_t* src = zip_source_buffer_create(memory->data(), memory->size(), 0, &err);
    if (src) {
      z = zip_open_from_source(src, flags, &err);
      if (!z) zip_source_free(src);
    }
  } else {
    int code = 0;
    z = zip_open(file.c_str(), flags, &code);
    if (!z) zip_error_init_with_code(&err, code);
  }
  if (!z) {
    const std::string why = describe(&err);
    zip_error_fini(&err);
    throw InputError(file, why);
  }
  zip_error_fini(&err);
  return z;
}

}  // namespace

// A zip_t is not safe to share between threads, so each read borrows an idle handle (or opens
// another); at most one handle per concurrent reader is ever open.
struct ZipReader::Handles {
  std::mutex mutex;
  std::vector<zip_t*> idle;
  ~Handles() {
    for (zip_t* z : idle) zip_discard(z);
  }
};

namespace {

class Borrowed {
 public:
  Borrowed(std::mutex& m, std::vector<zip_t*>& idle, const std::string& file, const std::string* memory)
      : mutex_(m), idle_(idle) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) z_ = idle_.back(), idle_.pop_back();
    }
    if (!z_) z_ = open_handle(file, memory);
  }
  ~Borrowed() {
    std::lock_guard<std::mutex> lock(mutex_);
    idle_.push_back(z_);
  }
  Borrowed(const Borrowed&) = delete;
  Borrowed& operator=(const Borrowed&) = delete;
  zip_t* get() const { return z_; }

 private:
  std::mutex& mutex_;
  std::vector<zip_t*>& idle_;
  zip_t* z_ = nullptr;
};

}  // namespace

ZipReader::ZipReader(const std::filesystem::path& path) : path_(path), handles_(std::make_unique<Handles>()) {
  require_regular_file(path);
  note_input(path);
  read_directory();
}

ZipReader::ZipReader(std::string bytes, const std::string& name)
    : path_(name), memory_(std::move(bytes)), in_memory_(true), handles_(std::make_unique<Handles>()) {
  read_directory();
}

ZipReader::~ZipReader() = default;

void ZipReader::read_directory() {
  const std::string file = path_.string();
  zip_t* z = open_handle(file, in_memory_ ? &memory_ : nullptr);
  handles_->idle.push_back(z);
  const zip_int64_t count = zip_get_num_entries(z, 0);
  entries_.reserve(size_t(std::max<zip_int64_t>(count, 0)));
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    // Raw names: the bytes the archive holds, not libzip's guess at a CP437 -> UTF-8 conversion.
    if (zip_stat_index(z, zip_uint64_t(i), ZIP_FL_ENC_RAW, &st) != 0 || !(st.valid & ZIP_STAT_NAME)) {
      throw InputError(file, "damaged zip archive (central directory entry " + std::to_string(i) + ": " +
                                 describe(zip_get_error(z)) + ")");
    }
    ZipEntry en;
    en.name = st.name;
    en.index = zip_uint64_t(i);
    en.size = st.size;
    en.compressed_size = st.comp_size;
    en.crc32 = st.crc;
    en.method = st.comp_method;
    en.encrypted = st.encryption_method != ZIP_EM_NONE;
    entries_.push_back(std::move(en));
  }
}

std::string ZipReader::read(const ZipEntry& en) const {
  const std::string name = path_.string() + ":" + printable(en.name);
  if (en.encrypted) throw InputError(name, "encrypted zip entries are not supported");
  if (en.method != ZIP_CM_STORE && en.method != ZIP_CM_DEFLATE) {
    throw InputError(name, "zip compression method " + std::to_string(en.method) +
                               " is not supported (only stored and deflate)");
  }
  if (en.size > kMaxEntryBytes || en.compressed_size > kMaxEntryBytes) {
    throw InputError(name,
                     "absurd entry size " + std::to_string(std::max(en.size, en.compressed_size)) + " bytes");
  }
  try {
    check_allocation(en.size, "a zip entry");
  } catch (const MemoryLimitError& err) {
    throw InputError(name, err.what());
  }
  Borrowed handle(handles_->mutex, handles_->idle, path_.string(), in_memory_ ? &memory_ : nullptr);
  zip_file_t* f = zip_fopen_index(handle.get(), en.index, 0);
  if (!f) throw InputError(name, describe(zip_get_error(handle.get()), true));
  std::string out(en.size, '\0');
  uint64_t got = 0;
  char extra[1];
  for (;;) {
    // Read on past the stated size: libzip checks the CRC-32 and the size at the end of the data.
    const bool full = got == out.size();
    const zip_int64_t n = full ? zip_fread(f, extra, 1) : zip_fread(f, out.data() + got, out.size() - got);
    if (n < 0) {
      const std::string why = describe(zip_file_get_error(f), true);
      zip_fclose(f);
      throw InputError(name, why);
    }
    if (n == 0) break;
    if (full) {
      zip_fclose(f);
      throw InputError(name, "damaged zip entry (more data than its stated size)");
    }
    got += uint64_t(n);
  }
  zip_fclose(f);
  if (got != en.size) throw InputError(name, "damaged zip entry (less data than its stated size)");
  return out;
}

}  // namespace pelt
