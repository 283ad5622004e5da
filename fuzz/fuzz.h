#pragma once
// Shared by the libFuzzer targets: a low memory ceiling, and the rule every target enforces —
// a parser may refuse its input with InputError or MemoryLimitError (what the command line
// reports as bad input, exit 2) and nothing else: any other exception, crash, sanitizer report,
// leak or hang is a finding.

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace pelt::fuzz {

// 64 MiB: every allocation an input can ask for is checked against this before it is made.
inline void init() {
  set_memory_ceiling(size_t(64) << 20);
  set_progress_quiet(true);
  set_thread_count(1);
}

template <class F>
void run(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const MemoryLimitError&) {
  }
}

}  // namespace pelt::fuzz

// A target whose inputs may allocate up to `ceiling` bytes (decoders: a small ceiling keeps the
// fuzzer fast, since every allowed image is decoded in full).
#define PELT_FUZZ_TARGET_CEILING(ceiling, body)                             \
  extern "C" int LLVMFuzzerInitialize(int*, char***) {                      \
    pelt::fuzz::init();                                                     \
    pelt::set_memory_ceiling(ceiling);                                      \
    return 0;                                                               \
  }                                                                         \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    const std::string bytes(reinterpret_cast<const char*>(data), size);     \
    pelt::fuzz::run([&] { body; });                                         \
    return 0;                                                               \
  }

#define PELT_FUZZ_TARGET(body) PELT_FUZZ_TARGET_CEILING(size_t(64) << 20, body)
