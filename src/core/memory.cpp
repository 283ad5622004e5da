#include <pelt/core/memory.h>

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace pelt {
namespace {

size_t parse_size(const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || !(v > 0)) return 0;
  double mult = 1;
  switch (*end) {
    case 'k':
    case 'K':
      mult = 1024.0;
      break;
    case 'm':
    case 'M':
      mult = 1024.0 * 1024;
      break;
    case 'g':
    case 'G':
      mult = 1024.0 * 1024 * 1024;
      break;
    default:
      break;
  }
  return static_cast<size_t>(v * mult);
}

size_t default_ceiling() {
  if (const char* env = std::getenv("PELT_MEMORY_LIMIT")) {
    if (size_t v = parse_size(env)) return v;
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

size_t memory_ceiling() {
  return ceiling().load();
}
void set_memory_ceiling(size_t bytes) {
  ceiling().store(bytes);
}

MemoryLimitError::MemoryLimitError(size_t bytes, std::string what) : bytes_(bytes) {
  message_ = what + " would need " + format_bytes(bytes) + ", more than the memory limit of " +
             format_bytes(memory_ceiling()) + " (set PELT_MEMORY_LIMIT to change it)";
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
