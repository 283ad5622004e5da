#pragma once
// A memory ceiling checked against estimates before large allocations, so an absurd request
// (an image of 10^9 x 10^9 pixels, 10^12 micropolygons) is refused with a message saying how much
// it would need instead of crashing the machine. The default ceiling is 80% of physical memory;
// PELT_MEMORY_LIMIT (bytes, or with a K/M/G suffix) or set_memory_ceiling() changes it.

#include <cstddef>
#include <string>

namespace pelt {

size_t memory_ceiling();
void set_memory_ceiling(size_t bytes);

// Parses a byte count: a positive number with an optional K, M, G or T suffix (powers of 1024;
// "KiB", "MB", ... are accepted too), e.g. "4G", "1.5G", "512M", "1000000". False when malformed.
bool parse_byte_size(const std::string& text, size_t& bytes);

// Thrown when an allocation estimate exceeds the ceiling. apps/ reports it as bad input (exit 2)
// when it came from input, naming the file.
class MemoryLimitError : public std::exception {
 public:
  MemoryLimitError(size_t bytes, std::string what);
  const char* what() const noexcept override { return message_.c_str(); }
  size_t bytes() const { return bytes_; }

 private:
  size_t bytes_;
  std::string message_;
};

// Throws MemoryLimitError when `bytes` exceeds the ceiling; `what` names the buffer.
void check_allocation(size_t bytes, const char* what);

// Multiplies sizes, saturating at SIZE_MAX instead of overflowing.
size_t checked_mul(size_t a, size_t b);

// "1.5 GiB", "12.0 MiB", "512 B".
std::string format_bytes(size_t bytes);

}  // namespace pelt
