#include <pelt/io/atomic_file.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>

namespace fs = std::filesystem;

namespace pelt {
namespace {

std::mutex g_inputs_mutex;
std::set<fs::path>& inputs() {
  static std::set<fs::path> s;
  return s;
}

fs::path canonical_or_absolute(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? fs::absolute(p) : c;
}

}  // namespace

void note_input(const fs::path& path) {
  std::lock_guard lock(g_inputs_mutex);
  inputs().insert(canonical_or_absolute(path));
}

void refuse_if_input(const fs::path& path) {
  const fs::path c = canonical_or_absolute(path);
  std::lock_guard lock(g_inputs_mutex);
  if (inputs().count(c)) {
    throw InputError(path.string(), "refusing to write an output over an input file");
  }
}

std::vector<fs::path> noted_inputs() {
  std::lock_guard lock(g_inputs_mutex);
  return {inputs().begin(), inputs().end()};
}

AtomicOutput::AtomicOutput(fs::path final_path) : final_(std::move(final_path)) {
  refuse_if_input(final_);
  std::error_code ec;
  if (fs::is_directory(final_, ec))
    throw InputError(final_.string(), "is a folder, expected a file to write");
  const fs::path dir = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw InputError(final_.string(), "its folder does not exist");
  static std::atomic<unsigned> counter{0};
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on `"." + std::string&&`.
  std::string name = ".";
  name += final_.filename().string();
  name += ".tmp-";
  name += std::to_string(getpid());
  name += '-';
  name += std::to_string(counter++);
  temp_ = dir / name;
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw InputError(final_.string(), "cannot write: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) throw InputError(path.string(), std::string("cannot write: ") + std::strerror(errno));
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.flush();
    if (!f) throw InputError(path.string(), "write failed (disk full?)");
  }
  out.commit();
}

void require_regular_file(const fs::path& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    // Name the culprit when a folder on the way is a file ("a.obj/b.obj").
    for (fs::path p = path.parent_path(); !p.empty() && p != p.parent_path(); p = p.parent_path()) {
      std::error_code ec2;
      if (fs::is_regular_file(p, ec2))
        throw InputError(path.string(), "no such file (" + p.string() + " is a file, not a folder)");
    }
    throw InputError(path.string(), "no such file");
  }
  if (fs::is_directory(st)) throw InputError(path.string(), "is a folder, expected a file");
  if (!fs::is_regular_file(st)) throw InputError(path.string(), "is not a regular file");
}

std::string read_file(const fs::path& path) {
  require_regular_file(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string(), std::string("cannot read: ") + std::strerror(errno));
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string(), "cannot read its size: " + ec.message());
  try {
    check_allocation(size, "reading it");
  } catch (const MemoryLimitError& e) {
    throw InputError(path.string(), e.what());
  }
  std::string s(size, '\0');
  f.read(s.data(), std::streamsize(size));
  if (size_t(f.gcount()) != size) throw InputError(path.string(), "cannot read (short read)");
  note_input(path);
  return s;
}

}  // namespace pelt
