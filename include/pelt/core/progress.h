#pragma once
// Progress of long work (BTF import and synthesis, unit synthesis, benchmarks) on stderr: a bar
// with an ETA when stderr is a terminal, one plain line per tenth otherwise, nothing when quiet.

#include <chrono>
#include <cstddef>
#include <string>

namespace pelt {

void set_progress_quiet(bool quiet);
bool progress_quiet();

class Progress {
 public:
  Progress(std::string label, size_t total);
  // Ends the line: "done in ..." after finish() or a normal end of scope, "stopped after ..." when
  // the scope is left by an exception (the work failed).
  ~Progress();
  // Marks `n` more steps done; thread-safe.
  void advance(size_t n = 1);
  void finish();

 private:
  void draw(size_t done);
  void end(bool failed);
  std::string label_;
  size_t total_;
  size_t done_ = 0;
  int last_tenth_ = -1;
  bool tty_;
  bool finished_ = false;
  int exceptions_at_start_ = 0;  // std::uncaught_exceptions() when constructed
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace pelt
