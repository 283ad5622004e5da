// `pelt unit compare A B`: a unit against itself and against another, as text and JSON; a unit
// that is not one, or one without A's views, exits 2 naming it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

TEST(UnitCompareCli, AUnitAgainstItselfAndAgainstAnother) {
  const std::string fur = q(testing::data_dir() / "units/fur"),
                    acq = q(testing::data_dir() / "units/fur_acquired");
  auto r = run_pelt("unit compare " + fur + " " + fur + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["matte_iou"].get<double>(), 1.0);
  EXPECT_NEAR(j["profile_l1"].get<double>(), 0.0, 1e-9);
  ASSERT_EQ(j["views"].size(), 5u);
  r = run_pelt("unit compare " + fur + " " + acq + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  // The synthetic lock is not the acquired one: different strands, and a Kajiya-Kay gray under a
  // key light against a white furnace's nearly flat one.
  EXPECT_LT(j["matte_iou"].get<double>(), 0.8);
  EXPECT_GT(j["contrast_log"].get<double>(), 0.5);
  EXPECT_GT(j["views"][0]["contrast_a"].get<double>(), j["views"][0]["contrast_b"].get<double>());
  r = run_pelt("unit compare " + fur + " " + acq);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("matte IoU"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nmean: matte IoU "), std::string::npos) << r.out;
}

TEST(UnitCompareCli, BadUnitsExitTwoNamingThem) {
  testing::TempDir tmp;
  const std::string fur = q(testing::data_dir() / "units/fur");
  auto r = run_pelt("unit compare " + fur + " " + q(tmp / "none"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find((tmp / "none").string()), std::string::npos) << r.err;
  // The isotropic unit has no view at theta 160, phi 90 to set against the anisotropic one's.
  const std::string fur_path = (testing::data_dir() / "units/fur").string();
  r = run_pelt("unit compare " + q(testing::data_dir() / "units/fur_aniso") + " " + fur);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(fur_path + ": no view at theta 160, phi 90"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pelt
