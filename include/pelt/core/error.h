#pragma once
// Errors in three tiers (docs/design.md, "Errors"):
//  - a broken contract inside pelt: PELT_CHECK(cond) << "context", which aborts with the values;
//  - bad input from the user: throw InputError(file, "what is wrong"); apps/ prints
//    "pelt: error: FILE: what is wrong" and exits 2;
//  - bad usage of the command line: UsageError, also exit 2.
// The library never prints errors or exits on its own.

#include <sstream>
#include <stdexcept>
#include <string>

namespace pelt {

// Bad input: names the file (or "<set>" for command-line overrides) and what is wrong with it.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, const std::string& what)
      : std::runtime_error(file.empty() ? what : file + ": " + what), file_(std::move(file)), detail_(what) {}
  const std::string& file() const { return file_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  std::string detail_;
};

// Bad command-line usage (a missing argument, an unknown option, a bad value).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
class CheckFailure {
 public:
  CheckFailure(const char* cond, const char* file, int line);
  [[noreturn]] ~CheckFailure();
  template <class T>
  CheckFailure& operator<<(const T& v) {
    os_ << v;
    return *this;
  }

 private:
  std::ostringstream os_;
};
}  // namespace detail

}  // namespace pelt

// PELT_CHECK(cond) << "extra context"; aborts with file, line, condition and context when false.
#define PELT_CHECK(cond) \
  if (cond) {            \
  } else                 \
    ::pelt::detail::CheckFailure(#cond, __FILE__, __LINE__)
