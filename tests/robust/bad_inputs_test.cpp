// tests/bad_inputs/: a corpus of malformed files, each run through the pelt subcommand that reads
// it. cases.json gives, per case, the command line (run in tests/bad_inputs/, "{out}" a fresh
// empty folder for outputs) and the exact message it must end with. Every case must exit 2 with
// that message as the last line of stderr, never crash, leave no file in {out} (no partial or
// temporary output) and change nothing in the corpus.

#include <pelt/io/json_reader.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace pelt;
namespace pt = pelt::testing;

namespace {

fs::path corpus_dir() {
  return fs::path(PELT_SOURCE_DIR) / "tests/bad_inputs";
}

struct Case {
  std::string name, run, error;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << "pelt " << c.run;
}

std::vector<Case> load_cases() {
  const Json doc = Json::parse(pt::read_text(corpus_dir() / "cases.json"));
  std::vector<Case> out;
  for (const Json& c : doc.at("cases")) {
    out.push_back(
        {c.at("name").get<std::string>(), c.at("run").get<std::string>(), c.at("error").get<std::string>()});
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

// Every file of the corpus with its bytes.
std::map<std::string, std::string> snapshot() {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(corpus_dir())) {
    if (e.is_regular_file())
      files[fs::relative(e.path(), corpus_dir()).string()] = pt::read_text(e.path());
    else if (e.is_directory())
      files[fs::relative(e.path(), corpus_dir()).string() + "/"] = "";
  }
  return files;
}

std::string listing(const fs::path& dir) {
  std::string s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) s += " " + e.path().filename().string();
  return s;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, RefusedWithItsMessage) {
  const Case& c = GetParam();
  pt::TempDir out;
  const auto before = snapshot();
  const auto r = pt::run_pelt_in(corpus_dir(), replace_all(c.run, "{out}", out.path().string()));
  const std::string expected = "pelt: error: " + replace_all(c.error, "{out}", out.path().string()) + "\n";
  EXPECT_EQ(r.status, 2) << "pelt " << c.run << "\n" << r.err;
  ASSERT_GE(r.err.size(), expected.size()) << r.err;
  EXPECT_EQ(r.err.substr(r.err.size() - expected.size()), expected) << "pelt " << c.run;
  EXPECT_EQ(r.err.find("pelt: error:"), r.err.size() - expected.size()) << "more than one error:\n" << r.err;
  for (const char* bad : {"Sanitizer", "runtime error", "terminate", "Aborted", "Segmentation"})
    EXPECT_EQ(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(out.path())) << "left behind:" << listing(out.path());
  EXPECT_TRUE(snapshot() == before) << "the corpus changed";
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

// No file in the corpus without a case that reads it (or its folder).
TEST(BadInputs, EveryFileHasACase) {
  const std::vector<Case> cases = load_cases();
  for (const auto& e : fs::recursive_directory_iterator(corpus_dir())) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), corpus_dir()).string();
    if (rel == "cases.json" || rel == "make_inputs.py" || e.path().filename() == ".keep") continue;
    if (rel.rfind("fuzz/", 0) == 0) continue;  // fuzz_regressions_test.cpp runs these
    bool used = false;
    for (fs::path p = rel; !p.empty() && !used; p = p.parent_path()) {
      for (const Case& c : cases) used |= c.run.find(p.string()) != std::string::npos;
    }
    EXPECT_TRUE(used) << rel << " is used by no case in cases.json";
  }
}

}  // namespace
