#pragma once
// Helpers shared by the test suites: temporary folders, running the pelt binary, small files.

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

}  // namespace pelt::testing
