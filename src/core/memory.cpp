#include <pelt/core/memory.h>

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace pelt {
namespace {

size_t default_ceiling() {
  if (const char* env = std::getenv("PELT_MEMORY_LIMIT")) {
    size_t v = 0;
    if (parse_byte_size(env, v)) return v;  // apps/ refuses a malformed value with a message
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return static_cast<size_t>(double(pages) * double(page) * 0.8);
  return size_t(8) << 30;
}

std::atomic<size_t>& ceiling() {
  static std::atomic<size_t> c{default_ceiling()};
  return c;
}

}  // namespace

bool parse_byte_size(const std::string& text, size_t& bytes) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || errno != 0 || !(v > 0) || !std::isfinite(v) ||
      !std::isdigit(static_cast<unsigned char>(*s)))
    return false;
  std::string unit(end);
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double mult = 0;
  if (unit.empty() || unit == "B")
    mult = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB")
    mult = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB")
    mult = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GIB")
    mult = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TIB")
    mult = 1024.0 * 1024 * 1024 * 1024;
  else
    return false;
  const double b = v * mult;
  if (b < 1 || b >= 1.8e19) return false;
  bytes = static_cast<size_t>(b);
  return true;
}

size_t memory_ceiling() {
  return ceiling().load();
}
void set_memory_ceiling(size_t bytes) {
  ceiling().store(bytes);
}

MemoryLimitError::MemoryLimitError(size_t bytes, std::string what) : bytes_(bytes) {
  message_ = what + " would need " + format_bytes(bytes) + ", more than the memory limit of " +
             format_bytes(memory_ceiling()) + " (--memory-limit or PELT_MEMORY_LIMIT changes it)";
}

void check_allocation(size_t bytes, const char* what) {
  if (bytes > memory_ceiling()) throw MemoryLimitError(bytes, what);
}

size_t checked_mul(size_t a, size_t b) {
  if (a != 0 && b > std::numeric_limits<size_t>::max() / a) return std::numeric_limits<size_t>::max();
  return a * b;
}

std::string format_bytes(size_t bytes) {
  char buf[64];
  const double b = double(bytes);
  if (bytes == std::numeric_limits<size_t>::max()) return "more than 16 EiB";
  if (b >= 1024.0 * 1024 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f TiB", b / (1024.0 * 1024 * 1024 * 1024));
  else if (b >= 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else if (b >= 1024.0)
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%zu B", bytes);
  return buf;
}

}  // namespace pelt
