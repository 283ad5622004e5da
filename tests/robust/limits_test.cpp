// The memory ceiling from the command line and the environment, unreadable inputs, and inputs
// that would make a naive parser recurse or allocate without bound.

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace pelt;
namespace pt = pelt::testing;

namespace {
std::string bunny() {
  return pt::shell_quote((pt::data_dir() / "meshes/bunny.obj").string());
}
}  // namespace

TEST(MemoryLimit, ParsesByteSizes) {
  size_t b = 0;
  ASSERT_TRUE(parse_byte_size("4G", b));
  EXPECT_EQ(b, size_t(4) << 30);
  ASSERT_TRUE(parse_byte_size("1.5g", b));
  EXPECT_EQ(b, size_t(3) << 29);
  ASSERT_TRUE(parse_byte_size("512MiB", b));
  EXPECT_EQ(b, size_t(512) << 20);
  ASSERT_TRUE(parse_byte_size("1000000", b));
  EXPECT_EQ(b, 1000000u);
  ASSERT_TRUE(parse_byte_size("2T", b));
  EXPECT_EQ(b, size_t(2) << 40);
  for (const char* bad : {"", "G", "-1G", "0", "4X", "4 G", "nan", "inf", "1e30G", "12abc", " 5"})
    EXPECT_FALSE(parse_byte_size(bad, b)) << bad;
}

TEST(MemoryLimit, OptionBeforeOrAfterTheSubcommand) {
  const auto before = pt::run_pelt("--memory-limit 1K info " + bunny());
  EXPECT_EQ(before.status, 2) << before.err;
  // The message names the file that would not fit.
  EXPECT_NE(before.err.find("pelt: error: " + (pt::data_dir() / "meshes/bunny.obj").string() +
                            ": reading it would need "),
            std::string::npos)
      << before.err;
  EXPECT_NE(before.err.find(
                "more than the memory limit of 1.0 KiB (--memory-limit or PELT_MEMORY_LIMIT changes it)"),
            std::string::npos)
      << before.err;
  const auto after = pt::run_pelt("info " + bunny() + " --memory-limit 1K");
  EXPECT_EQ(after.status, 2) << after.err;
  EXPECT_NE(after.err.find("more than the memory limit of 1.0 KiB"), std::string::npos) << after.err;
  const auto nested =
      pt::run_pelt("unit info '" + (pt::data_dir() / "units/fur").string() + "' --memory-limit 2K");
  EXPECT_EQ(nested.status, 2) << nested.err;
  EXPECT_NE(nested.err.find("more than the memory limit of 2.0 KiB"), std::string::npos) << nested.err;
  const auto fine = pt::run_pelt("--memory-limit 1G info " + bunny());
  EXPECT_EQ(fine.status, 0) << fine.err;
}

TEST(MemoryLimit, BadValuesAreUsageErrors) {
  const auto r = pt::run_pelt("--memory-limit lots info " + bunny());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("expected a byte count such as 4G, 512M or 1000000, got 'lots'"), std::string::npos)
      << r.err;
  ::setenv("PELT_MEMORY_LIMIT", "12Q", 1);
  const auto env = pt::run_pelt("info " + bunny());
  ::setenv("PELT_MEMORY_LIMIT", "1K", 1);
  const auto env_small = pt::run_pelt("info " + bunny());
  ::unsetenv("PELT_MEMORY_LIMIT");
  EXPECT_EQ(env.status, 2);
  EXPECT_EQ(env.err,
            "pelt: error: PELT_MEMORY_LIMIT: expected a byte count such as 4G, 512M or 1000000, got '12Q'\n");
  EXPECT_EQ(env_small.status, 2);
  EXPECT_NE(env_small.err.find("more than the memory limit of 1.0 KiB"), std::string::npos) << env_small.err;
}

TEST(Inputs, UnreadableFile) {
  pt::TempDir tmp;
  fs::copy_file(pt::data_dir() / "meshes/bunny.obj", tmp / "locked.obj");
  ::chmod((tmp / "locked.obj").c_str(), 0);
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permission bits are not enforced";
  const auto r = pt::run_pelt("info '" + (tmp / "locked.obj").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "locked.obj").string() + ": cannot read: Permission denied\n");
}

TEST(Inputs, DeeplyNestedJsonIsRefusedWithoutRecursing) {
  // A million nested arrays where the mesh path belongs: parsing and the message must not recurse.
  const std::string text = "{\"mesh\": " + std::string(1000000, '[') + std::string(1000000, ']') + "}";
  try {
    parse_scene_text(text, "deep.json", ".");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "deep.json: mesh: expected an object, got an array");
  }
}
