#include <pelt/core/progress.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>

namespace pelt {
namespace {
std::atomic<bool> g_quiet{false};
std::mutex g_mutex;
}  // namespace

void set_progress_quiet(bool quiet) {
  g_quiet = quiet;
}
bool progress_quiet() {
  return g_quiet;
}

Progress::Progress(std::string label, size_t total, Lines lines)
    : label_(std::move(label)),
      total_(total ? total : 1),
      tty_(isatty(STDERR_FILENO) != 0),
      counted_(total > 0),
      lines_(lines) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  exceptions_at_start_ = std::uncaught_exceptions();
  if (!counted_ && tty_ && !g_quiet) {
    std::lock_guard lock(g_mutex);
    std::fprintf(stderr, "\r\033[K%s ...", label_.c_str());
    std::fflush(stderr);
  }
}

Progress::~Progress() {
  end(std::uncaught_exceptions() > exceptions_at_start_);
}

void Progress::advance(size_t n) {
  std::lock_guard lock(g_mutex);
  done_ += n;
  draw(done_);
}

void Progress::reach(size_t done) {
  std::lock_guard lock(g_mutex);
  if (done <= done_) return;
  done_ = std::min(done, total_);
  draw(done_);
}

void ProgressRange::at(double fraction) const {
  if (!progress) return;
  const double f = from + std::clamp(fraction, 0.0, 1.0) * (to - from);
  progress->reach(size_t(f * double(progress->total())));
}

void Progress::finish() {
  end(false);
}

void Progress::end(bool failed) {
  std::lock_guard lock(g_mutex);
  if (finished_) return;
  finished_ = true;
  if (g_quiet) return;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s: %s %.1f s\n", label_.c_str(), failed ? "stopped after" : "done in", secs);
}

void Progress::draw(size_t done) {
  if (g_quiet || finished_ || !counted_) return;
  const auto now = std::chrono::steady_clock::now();
  const double frac = double(done) / double(total_);
  const double secs = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
    last_draw_ = now;
    const int width = 30, filled = int(frac * width);
    std::string bar(size_t(filled), '#');
    bar.resize(width, '.');
    const double eta = frac > 0 ? secs * (1 - frac) / frac : 0;
    std::fprintf(stderr, "\r%s [%s] %3d%%  eta %.0f s", label_.c_str(), bar.c_str(), int(frac * 100), eta);
    std::fflush(stderr);
  } else if (lines_ == Lines::Tenths) {
    const int tenth = int(frac * 10);
    if (tenth == last_tenth_) return;
    last_tenth_ = tenth;
    std::fprintf(stderr, "%s: %d%% (%zu/%zu)\n", label_.c_str(), tenth * 10, done, total_);
  }
}

}  // namespace pelt
