#pragma once
// Helpers shared by the test suites: temporary folders, running the pelt binary, small files,
// image comparison.

#include <pelt/core/image.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace pelt::testing {

// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// `text` in single quotes for a POSIX shell (a quote inside is closed, escaped and reopened).
std::string shell_quote(const std::string& text);

void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

struct RunResult {
  int status = -1;  // exit status
  std::string out, err;
};
// Runs the built pelt binary with `args` (a shell-quoted string), capturing stdout and stderr.
RunResult run_pelt(const std::string& args);
// The same with `cwd` as the working folder (so messages name files as relative paths).
RunResult run_pelt_in(const std::filesystem::path& cwd, const std::string& args);

std::filesystem::path data_dir();       // the project's data/ folder
std::filesystem::path test_data_dir();  // tests/data/

// A region of an image: [x0, x1) x [y0, y1); the default (x1, y1 < 0) reaches the image's edge.
struct Region {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};
// PSNR in dB of a's colour against b's (same size) over `region`, on the sRGB encoding of the
// colour as a viewer shows it over black (RGB times alpha where there is an alpha channel,
// clamped to [0, 1]); 99 where the two are equal.
double psnr(const Image& a, const Image& b, Region region = {});

// Passes when `actual` matches the golden image `expected` with at least `min_db` PSNR. On a
// failure it writes the actual image and a difference image (|actual − expected| of the encoded
// colour, times 4) as NAME_actual.png and NAME_diff.png into a folder under the temp dir, and
// names them in the message, so the failure can be looked at.
::testing::AssertionResult matches_golden(const std::string& name, const Image& actual, const Image& expected,
                                          double min_db);

}  // namespace pelt::testing
