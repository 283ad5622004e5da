#include <pelt/core/error.h>

#include <cstdio>
#include <cstdlib>

namespace pelt::detail {

CheckFailure::CheckFailure(const char* cond, const char* file, int line) {
  os_ << file << ":" << line << ": check failed: " << cond << " ";
}

CheckFailure::~CheckFailure() {
  std::fprintf(stderr, "pelt: internal error: %s\n", os_.str().c_str());
  std::abort();
}

}  // namespace pelt::detail
