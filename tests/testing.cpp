#include "testing.h"

#include <unistd.h>

#include <sys/wait.h>
#include <atomic>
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

}  // namespace pelt::testing
