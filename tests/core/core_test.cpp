#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>
#include <pelt/core/rng.h>

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

namespace pelt {

TEST(Srgb, EightBitRoundTripIsExact) {
  for (int i = 0; i < 256; ++i) EXPECT_EQ(linear_to_srgb8(srgb8_to_linear(uint8_t(i))), i) << i;
}

TEST(Srgb, KnownValues) {
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404f, 1e-5f);
  EXPECT_NEAR(linear_to_srgb(0.21404f), 0.5f, 1e-5f);
  EXPECT_EQ(linear_to_srgb8(-1.0f), 0);
  EXPECT_EQ(linear_to_srgb8(2.0f), 255);
  EXPECT_EQ(linear_to_srgb8(std::nanf("")), 0);
}

TEST(Image, ConvertsChannels) {
  Image rgb(2, 1, 3);
  float* p = rgb.pixel(1, 0);
  p[0] = 1, p[1] = 0, p[2] = 0;
  const Image ga = rgb.converted(2);
  EXPECT_NEAR(ga.at(1, 0, 0), 0.2126f, 1e-6f);
  EXPECT_EQ(ga.at(1, 0, 1), 1.0f);
  const Image rgba = ga.converted(4);
  EXPECT_NEAR(rgba.at(1, 0, 2), 0.2126f, 1e-6f);
}

TEST(Rng, DeterministicPerSeedAndStream) {
  Rng a(7, 3), b(7, 3), c(7, 4);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint32_t x = a.next_u32();
    EXPECT_EQ(x, b.next_u32());
    differs |= x != c.next_u32();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, UniformInRangeAndBelowUnbiased) {
  Rng r(1);
  std::vector<int> hist(5, 0);
  for (int i = 0; i < 50000; ++i) {
    const float u = r.uniform();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    hist[r.below(5)]++;
  }
  for (int h : hist) EXPECT_NEAR(h, 10000, 400);
}

TEST(Memory, RefusesAbsurdAllocations) {
  EXPECT_THROW(check_allocation(size_t(1) << 62, "a test buffer"), MemoryLimitError);
  EXPECT_NO_THROW(check_allocation(1024, "a test buffer"));
  EXPECT_EQ(checked_mul(size_t(1) << 40, size_t(1) << 40), std::numeric_limits<size_t>::max());
  try {
    check_allocation(size_t(1) << 62, "a test buffer");
  } catch (const MemoryLimitError& e) {
    EXPECT_NE(
        std::string(e.what()).find("a test buffer would need 4194304.0 TiB, more than the memory limit"),
        std::string::npos)
        << e.what();
  }
}

TEST(Parallel, CoversRangeOnceOnAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    set_thread_count(threads);
    std::vector<std::atomic<int>> hits(10007);
    parallel_for(hits.size(), 100, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) hits[i]++;
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  }
  set_thread_count(0);
}

TEST(Parallel, InvokeRunsEveryJobWithNestedLoopsAndRethrows) {
  for (int threads : {1, 2, 4}) {
    set_thread_count(threads);
    // Jobs that each run a parallel loop of their own: every index of every job exactly once.
    std::vector<std::vector<std::atomic<int>>> hits(3);
    for (auto& h : hits) h = std::vector<std::atomic<int>>(5003);
    std::vector<std::function<void()>> jobs;
    for (size_t j = 0; j < hits.size(); ++j)
      jobs.push_back([&, j] {
        parallel_for(hits[j].size(), 64, [&](size_t b, size_t e) {
          for (size_t i = b; i < e; ++i) hits[j][i]++;
        });
      });
    parallel_invoke(jobs);
    for (auto& h : hits)
      for (auto& c : h) ASSERT_EQ(c.load(), 1) << threads << " threads";
    // A failing job's exception reaches the caller once the running jobs have returned.
    std::atomic<int> finished{0};
    jobs = {[&] { ++finished; }, [] { throw std::runtime_error("job failed"); }, [&] { ++finished; }};
    EXPECT_THROW(parallel_invoke(jobs), std::runtime_error);
    EXPECT_GE(finished.load(), 1);  // the first job, at least (with one thread: in order, up to the failure)
  }
  set_thread_count(0);
}

TEST(Math, OrthonormalBasisAndAngles) {
  for (Vec3 n : {Vec3(0, 0, 1), Vec3(0, 0, -1), glm::normalize(Vec3(1, 2, 3)), Vec3(1, 0, 0)}) {
    Vec3 t, b;
    orthonormal_basis(n, t, b);
    EXPECT_NEAR(glm::dot(t, n), 0, 1e-6);
    EXPECT_NEAR(glm::dot(b, n), 0, 1e-6);
    EXPECT_NEAR(glm::length(t), 1, 1e-6);
    EXPECT_NEAR(glm::dot(glm::cross(t, b), n), 1, 1e-6);
  }
  EXPECT_NEAR(angle_between(Vec3(1, 0, 0), Vec3(-1, 0, 0)), kPi, 1e-6);
  EXPECT_NEAR(angle_between(Vec3(1, 0, 0), Vec3(0, 1, 0)), kPi / 2, 1e-6);
}

}  // namespace pelt

namespace pelt {

TEST(Progress, SaysStoppedWhenTheWorkFails) {
  const bool was_quiet = progress_quiet();
  set_progress_quiet(false);
  testing::internal::CaptureStderr();
  {
    Progress ok("good work", 2);
    ok.advance(2);
  }
  try {
    Progress p("bad work", 4);
    p.advance();
    throw std::runtime_error("failed");
  } catch (const std::runtime_error&) {
  }
  const std::string err = testing::internal::GetCapturedStderr();
  set_progress_quiet(was_quiet);
  EXPECT_NE(err.find("good work: done in"), std::string::npos) << err;
  EXPECT_NE(err.find("bad work: stopped after"), std::string::npos) << err;
  EXPECT_EQ(err.find("bad work: done"), std::string::npos) << err;
}

}  // namespace pelt
