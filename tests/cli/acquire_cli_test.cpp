// End-to-end tests of `pelt acquire` without Blender: its checks, its refusal to overwrite, and
// the plumbing around the script (a stand-in `blender` that writes what the script would).
#include <gtest/gtest.h>

#include "testing.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

namespace pelt {
namespace {

namespace fs = std::filesystem;
using testing::run_pelt;

std::string quoted(const fs::path& p) {
  std::string s(1, '\'');  // appended, not "'" + ...: gcc 12 warns (-Wrestrict) on that form
  s += p.string();
  s += '\'';
  return s;
}

// A stand-in for blender: `body` is shell run with the arguments after "--" in "$@".
fs::path fake_blender(const testing::TempDir& tmp, const std::string& body) {
  const fs::path p = tmp / "blender";
  testing::write_text(p, "#!/bin/sh\nwhile [ \"$1\" != \"--\" ]; do shift; done; shift\n" + body + "\n");
  chmod(p.c_str(), 0755);
  return p;
}

// Writes a one-view unit into the folder after --unit-out, as acquire.py does.
const char* kWriteUnit =
    "while [ $# -gt 0 ]; do if [ \"$1\" = --unit-out ]; then out=$2; fi; shift; done\n"
    "printf '{\"kind\": \"isotropic\", \"views\": [{\"image\": \"v.png\", \"theta_deg\": 90}]}' > "
    "\"$out/unit.json\"\n"
    "printf 'fake' > \"$out/v.png\"";

TEST(CliAcquire, WithoutBlenderSaysHowToInstallItAndExits2) {
  testing::TempDir tmp;
  const std::string cmd = "/usr/bin/env -u PELT_BLENDER PATH=" + tmp.path().string() + " '" + PELT_BINARY +
                          "' acquire --material fur --unit " + quoted(tmp / "u") + " >" +
                          quoted(tmp / "out") + " 2>" + quoted(tmp / "err");
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  const std::string err = testing::read_text(tmp / "err");
  EXPECT_NE(err.find("pelt: error:"), std::string::npos) << err;
  EXPECT_NE(err.find("`blender` is not on PATH"), std::string::npos) << err;
  EXPECT_NE(err.find("apt-get install"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp / "u"));
}

TEST(CliAcquire, RefusesBadArguments) {
  testing::TempDir tmp;
  const fs::path blender = fake_blender(tmp, kWriteUnit);
  auto r = run_pelt("acquire --material wool --unit " + quoted(tmp / "u") + " --blender " + quoted(blender));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--material must be fur, carpet or towel"), std::string::npos) << r.err;
  r = run_pelt("acquire --material fur --blender " + quoted(blender));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nothing to acquire"), std::string::npos) << r.err;
  r = run_pelt("acquire --material fur --unit " + quoted(tmp / "u") + " --blender " + quoted(tmp / "nope"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not an executable"), std::string::npos) << r.err;
  r = run_pelt("acquire --material fur --unit " + quoted(tmp / "missing/u") + " --blender " +
               quoted(blender));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST(CliAcquire, WritesTheUnitAndRefusesToOverwriteItWithoutForce) {
  testing::TempDir tmp;
  const fs::path blender = fake_blender(tmp, kWriteUnit);
  const fs::path unit = tmp / "unit";
  auto r = run_pelt("acquire --material fur --unit " + quoted(unit) + " --blender " + quoted(blender));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(unit / "unit.json"));
  EXPECT_NE(r.out.find("wrote: " + unit.string()), std::string::npos) << r.out;
  testing::write_text(unit / "mine.txt", "keep");
  r = run_pelt("acquire --material fur --unit " + quoted(unit) + " --blender " + quoted(blender));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("exists (give --force to replace it)"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(unit / "mine.txt"));
  r = run_pelt("acquire --material fur --unit " + quoted(unit) + " --force --blender " + quoted(blender));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(unit / "mine.txt"));  // replaced as a whole
  EXPECT_TRUE(fs::is_regular_file(unit / "unit.json"));
  // Nothing of the run is left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries += e.path().filename() != "blender";
  EXPECT_EQ(entries, 1);
}

TEST(CliAcquire, AFailedRenderLeavesNothingAndTheOldOutputIntact) {
  testing::TempDir tmp;
  const fs::path unit = tmp / "unit";
  fs::create_directories(unit);
  testing::write_text(unit / "old.txt", "old");
  const fs::path blender = fake_blender(tmp, "echo 'Cycles: out of luck' >&2; exit 3");
  const auto r =
      run_pelt("acquire --material carpet --unit " + quoted(unit) + " --force --blender " + quoted(blender));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("failed (exit status 3)"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(unit / "old.txt"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries += e.path().filename() != "blender";
  EXPECT_EQ(entries, 1);
}

TEST(CliAcquire, PassesTheMaterialAndSizesToTheScript) {
  testing::TempDir tmp;
  const fs::path blender =
      fake_blender(tmp, std::string("echo \"$@\" > ") + quoted(tmp / "args") + "\n" + kWriteUnit);
  const auto r = run_pelt(
      "acquire --material towel --seed 7 --unit-size 64 --samples 9 --density 2.5 "
      "--elevation 70 --strand-length 0.05 --unit " +
      quoted(tmp / "u") + " --blender " + quoted(blender));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string args = testing::read_text(tmp / "args");
  EXPECT_NE(args.find("--density 2.5 --elevation 70 --strand-length 0.05"), std::string::npos) << args;
  EXPECT_NE(args.find("--material towel --seed 7 --unit-size 64"), std::string::npos) << args;
  EXPECT_NE(args.find("--samples 9"), std::string::npos) << args;
  EXPECT_NE(args.find("--unit-out " + (tmp / "u").string() + ".acquire-"), std::string::npos) << args;
  EXPECT_NE(args.find("--unit-light furnace"), std::string::npos) << args;  // the default
  auto again = run_pelt("acquire --material fur --unit-light key --unit " + quoted(tmp / "k") +
                        " --blender " + quoted(blender));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(testing::read_text(tmp / "args").find("--unit-light key"), std::string::npos);
  again = run_pelt("acquire --material carpet --unit-light in-fur --unit " + quoted(tmp / "f") +
                   " --blender " + quoted(blender));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(testing::read_text(tmp / "args").find("--unit-light in-fur"), std::string::npos);
  again = run_pelt("acquire --material fur --unit-light sun --unit " + quoted(tmp / "s") + " --blender " +
                   quoted(blender));
  EXPECT_EQ(again.status, 2) << again.err;
}

// -q: Blender's progress lines (its stdout) are not shown; what pelt wrote still is, and
// Blender's errors (its stderr) would be.
TEST(CliAcquire, QuietHidesBlendersProgress) {
  testing::TempDir tmp;
  const fs::path blender = fake_blender(tmp, std::string("echo 'Fra:1 Sample 1/128'\n") + kWriteUnit);
  auto r = run_pelt("acquire --material fur --unit " + quoted(tmp / "u") + " --blender " + quoted(blender));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Fra:1 Sample"), std::string::npos) << r.out;
  r = run_pelt("acquire -q --material fur --unit " + quoted(tmp / "v") + " --blender " + quoted(blender));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("Fra:1 Sample"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote: " + (tmp / "v").string()), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pelt
