#include "testing.h"

#include <pelt/io/image_io.h>

#include <unistd.h>

#include <sys/wait.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;

namespace pelt::testing {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("pelt-test-" + std::to_string(getpid()) + "-" +
                                       std::to_string(counter++) + "-" + std::to_string(rd() % 100000));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string shell_quote(const std::string& text) {
  // Built by appending: GCC 12 reports a false -Wrestrict on `"'" + std::string&&`.
  std::string q = "'";
  for (char c : text) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  q += '\'';
  return q;
}

RunResult run_pelt(const std::string& args) {
  return run_pelt_in({}, args);
}

RunResult run_pelt_in(const fs::path& cwd, const std::string& args) {
  TempDir tmp;
  const fs::path out = tmp / "out", err = tmp / "err";
  const std::string cd = cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ";
  const std::string cmd =
      cd + "'" + PELT_BINARY + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int rc = std::system(cmd.c_str());
  RunResult r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

fs::path data_dir() {
  return PELT_DATA_DIR;
}
fs::path test_data_dir() {
  return PELT_TEST_DATA;
}

namespace {

// The colour as psnr() compares it: sRGB-encoded, times alpha, clamped.
float shown(const Image& im, int x, int y, int c) {
  const float* p = im.pixel(x, y);
  const float a = im.channels() == 4 || im.channels() == 2 ? p[im.channels() - 1] : 1.0f;
  const int ch = im.channels() >= 3 ? c : 0;
  return linear_to_srgb(std::clamp(p[ch] * a, 0.0f, 1.0f));
}

Region clamp_region(const Image& a, Region r) {
  if (r.x1 < 0) r.x1 = a.width();
  if (r.y1 < 0) r.y1 = a.height();
  return r;
}

}  // namespace

double psnr(const Image& a, const Image& b, Region region) {
  const Region r = clamp_region(a, region);
  double se = 0;
  size_t n = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = double(shown(a, x, y, c)) - double(shown(b, x, y, c));
        se += d * d, ++n;
      }
  return se <= 0 || n == 0 ? 99.0 : 10.0 * std::log10(double(n) / se);
}

::testing::AssertionResult matches_golden(const std::string& name, const Image& actual, const Image& expected,
                                          double min_db) {
  if (actual.width() != expected.width() || actual.height() != expected.height())
    return ::testing::AssertionFailure()
           << name << ": " << actual.width() << "x" << actual.height() << " against a golden image of "
           << expected.width() << "x" << expected.height();
  const double p = psnr(actual, expected);
  if (p >= min_db) return ::testing::AssertionSuccess();
  const fs::path dir = fs::temp_directory_path() / "pelt-golden-failures";
  fs::create_directories(dir);
  Image diff(actual.width(), actual.height(), 3);
  for (int y = 0; y < actual.height(); ++y)
    for (int x = 0; x < actual.width(); ++x)
      for (int c = 0; c < 3; ++c) {  // the encoded difference, written as that code
        const float e = std::min(1.0f, 4.0f * std::abs(shown(actual, x, y, c) - shown(expected, x, y, c)));
        diff.at(x, y, c) = srgb8_to_linear(uint8_t(std::lround(255.0f * e)));
      }
  const fs::path a = dir / (name + "_actual.png"), d = dir / (name + "_diff.png");
  write_png(a, actual);
  write_png(d, diff);
  return ::testing::AssertionFailure()
         << name << ": PSNR " << p << " dB, below " << min_db << " dB; wrote " << a << " and " << d;
}

}  // namespace pelt::testing
