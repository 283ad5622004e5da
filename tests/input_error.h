#pragma once
// For tests of messages: what a parser says of bad input.

#include <pelt/core/error.h>

#include <string>

namespace pelt::testing {

// The message of the InputError that `run` throws, or `if_none` when it throws none.
template <class F>
std::string input_error(F&& run, const std::string& if_none = "no error") {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  }
  return if_none;
}

}  // namespace pelt::testing
