#pragma once
// Progress of long work (BTF import and synthesis, unit synthesis, sampling, the stages of a
// render) on stderr: a bar with an ETA when stderr is a terminal, plain lines otherwise (one per
// tenth, or only the closing one), nothing when quiet.

#include <chrono>
#include <cstddef>
#include <string>

namespace pelt {

void set_progress_quiet(bool quiet);
bool progress_quiet();

class Progress {
 public:
  // What is printed when stderr is not a terminal: a line per tenth and the closing line, or
  // only the closing one ("a line per stage").
  enum class Lines { Tenths, End };
  // `total` steps; 0 when the work cannot be counted (a terminal then shows the label and
  // "..." until the work ends).
  Progress(std::string label, size_t total, Lines lines = Lines::Tenths);
  // Ends the line: "done in ..." after finish() or a normal end of scope, "stopped after ..." when
  // the scope is left by an exception (the work failed).
  ~Progress();
  // Marks `n` more steps done; thread-safe.
  void advance(size_t n = 1);
  // Marks the work done up to step `done` (never back); thread-safe.
  void reach(size_t done);
  size_t total() const { return total_; }
  void finish();

 private:
  void draw(size_t done);
  void end(bool failed);
  std::string label_;
  size_t total_;
  size_t done_ = 0;
  int last_tenth_ = -1;
  bool tty_;
  bool counted_;
  Lines lines_;
  bool finished_ = false;
  int exceptions_at_start_ = 0;  // std::uncaught_exceptions() when constructed
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// A share [from, to) of a Progress (fractions of its total) handed to a function that does one
// part of the work, so that its phases advance the caller's one bar. Empty: no progress.
struct ProgressRange {
  Progress* progress = nullptr;
  double from = 0, to = 1;
  // Marks `fraction` (0..1) of this share done.
  void at(double fraction) const;
  // The part [a, b) of this share, as a share of the same Progress.
  ProgressRange part(double a, double b) const {
    return {progress, from + a * (to - from), from + b * (to - from)};
  }
};

}  // namespace pelt
