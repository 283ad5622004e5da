// Kernels of a frame on the default scene at 1024x1024: the whole frame, and the pattern pass
// with the thresholds in one traversal against one traversal per threshold.
#include <pelt/core/parallel.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

// A scene and its CPU renderer.
struct Cpu {
  pelt::Scene scene;
  pelt::CpuRenderer renderer{scene};
  explicit Cpu(const char* single_traversal)
      : scene(pelt::parse_scene(std::filesystem::path(PELT_DATA_DIR) / "../examples/bunny_fur.json",
                                {std::string("pattern.single_traversal=") + single_traversal})) {}
};

Cpu& cpu(bool single_traversal) {
  static Cpu one("true"), many("false");
  return single_traversal ? one : many;
}

void BM_Frame(benchmark::State& state) {
  pelt::set_thread_count(int(state.range(0)));
  Cpu& c = cpu(true);
  const pelt::Camera cam = c.scene.camera(1024, 1024);
  pelt::Frame f;  // reused, as an interactive loop does (no per-frame allocation)
  for (auto _ : state) {
    c.renderer.render(cam, f);
    benchmark::DoNotOptimize(f.final.data().data());
  }
  pelt::set_thread_count(0);
}
BENCHMARK(BM_Frame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PatternPass(benchmark::State& state) {
  Cpu& c = cpu(state.range(0) == 1);
  const pelt::Camera cam = c.scene.camera(1024, 1024);
  double pattern_ms = 0;
  pelt::Frame f;
  for (auto _ : state) {
    c.renderer.render(cam, f);
    pattern_ms += f.timings.pattern_ms;
  }
  state.counters["pattern_ms"] = pattern_ms / double(state.iterations());
}
BENCHMARK(BM_PatternPass)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
