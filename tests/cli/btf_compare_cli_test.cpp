// `pelt btf compare A B`: luminance ratios of one BTF against another over the direction pairs
// both sample; bad files exit 2 naming the file.
#include <pelt/btf/pbtf.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace pelt {
namespace {

using testing::run_pelt;
std::string q(const fs::path& p) {
  return testing::shell_quote(p.string());
}

// Views (0, 0) and (45, 0) [+ (45, 90)], lights (0, 0) and (60, 180); every value `gray` times
// the light's index + 1.
void write_small(const fs::path& path, float gray, bool third_view = false) {
  std::vector<HemiDirection> views = {{0, 0}, {45, 0}}, lights = {{0, 0}, {60, 180}};
  if (third_view) views.push_back({45, 90});
  LowPassBtf b(views, lights, 1);
  for (int v = 0; v < b.view_count(); ++v)
    for (int l = 0; l < b.light_count(); ++l) b.set_sample(0, 0, v, l, Vec3(gray * float(l + 1)));
  write_pbtf(path, b, PbtfPrecision::Float);
}

TEST(BtfCompareCli, ABtfAgainstItselfIsRatioOne) {
  const std::string fur = q(testing::data_dir() / "btf/fur.pbtf");
  const auto r = run_pelt("btf compare " + fur + " " + fur);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("pairs:  6561 compared (81 views x 81 lights in both)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("luminance A/B: 1.000 (geometric mean), mean |log ratio| 0.000"), std::string::npos)
      << r.out;
}

TEST(BtfCompareCli, PrintsTheRatiosOverallByElevationAndByAzimuth) {
  testing::TempDir tmp;
  write_small(tmp / "a.pbtf", 0.1f, true);
  write_small(tmp / "b.pbtf", 0.2f);
  const auto r = run_pelt("btf compare " + q(tmp / "a.pbtf") + " " + q(tmp / "b.pbtf"));
  ASSERT_EQ(r.status, 0) << r.err;
  // A has a view B lacks: 2 views x 2 lights in common, every value half of B's.
  EXPECT_NE(r.out.find("pairs:  4 compared (2 views x 2 lights in both); 0 skipped (both below 0.001), 0 "
                       "raised to it"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("luminance A/B: 0.500 (geometric mean), mean |log ratio| 0.693; mean A 0.1500, mean B "
                       "0.3000"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("light theta     pairs      A/B  mean|log|    mean A    mean B"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\n60                  2    0.500      0.693    0.2000    0.4000\n"),
            std::string::npos)
      << r.out;
  // View (45, 0) with light (60, 180): the light opposite the eye; the others touch the normal.
  EXPECT_NE(r.out.find("\nnormal              3 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n135-180             1 "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\n0-45 "), std::string::npos) << r.out;  // empty bins are not printed
  // A floor above every value: nothing left to compare.
  const auto f = run_pelt("btf compare " + q(tmp / "a.pbtf") + " " + q(tmp / "b.pbtf") + " --floor 10");
  EXPECT_EQ(f.status, 2);
  EXPECT_EQ(f.err, "pelt: error: " + (tmp / "b.pbtf").string() +
                       ": every (view, light) pair it shares with " + (tmp / "a.pbtf").string() +
                       " is below the floor 10\n");
}

TEST(BtfCompareCli, BadFilesExitTwoNamingTheFile) {
  testing::TempDir tmp;
  const fs::path fur = testing::data_dir() / "btf/fur.pbtf";
  auto r = run_pelt("btf compare " + q(fur) + " " + q(tmp / "missing.pbtf"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("pelt: error: " + (tmp / "missing.pbtf").string() + ": ", 0), 0u) << r.err;
  testing::write_text(tmp / "text.pbtf", "not a BTF\n");
  r = run_pelt("btf compare " + q(tmp / "text.pbtf") + " " + q(fur));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("pelt: error: " + (tmp / "text.pbtf").string() + ": ", 0), 0u) << r.err;
  // No direction in common: views (0, 0), (45, 0) against a set of one view (30, 0).
  LowPassBtf other({{30, 0}}, {{30, 0}}, 1);
  write_pbtf(tmp / "other.pbtf", other);
  write_small(tmp / "a.pbtf", 0.1f);
  r = run_pelt("btf compare " + q(tmp / "a.pbtf") + " " + q(tmp / "other.pbtf"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "other.pbtf").string() +
                       ": shares no (view, light) direction pair with " + (tmp / "a.pbtf").string() + "\n");
  r = run_pelt("btf compare " + q(fur));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("B is required"), std::string::npos) << r.err;
  r = run_pelt("btf compare " + q(fur) + " " + q(fur) + " --floor 0");
  EXPECT_EQ(r.status, 2);
}

}  // namespace
}  // namespace pelt
