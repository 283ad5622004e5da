// Kernels of a frame on the default scene at 1024x1024: the whole frame, and the pattern pass
// with the thresholds in one traversal against one traversal per threshold.
#include <pelt/core/parallel.h>
#include <pelt/io/scene.h>
#include <pelt/render/renderer.h>

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

pelt::Renderer& renderer(bool single_traversal) {
  static pelt::Renderer one(
      pelt::parse_scene(std::filesystem::path(PELT_DATA_DIR) / "../examples/bunny_fur.json",
                        {"pattern.single_traversal=true"}));
  static pelt::Renderer many(
      pelt::parse_scene(std::filesystem::path(PELT_DATA_DIR) / "../examples/bunny_fur.json",
                        {"pattern.single_traversal=false"}));
  return single_traversal ? one : many;
}

void BM_Frame(benchmark::State& state) {
  pelt::set_thread_count(int(state.range(0)));
  auto& r = renderer(true);
  const pelt::Camera cam = r.camera(1024, 1024);
  pelt::Frame f;  // reused, as an interactive loop does (no per-frame allocation)
  for (auto _ : state) {
    r.render(cam, f);
    benchmark::DoNotOptimize(f.final.data().data());
  }
  pelt::set_thread_count(0);
}
BENCHMARK(BM_Frame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PatternPass(benchmark::State& state) {
  auto& r = renderer(state.range(0) == 1);
  const pelt::Camera cam = r.camera(1024, 1024);
  double pattern_ms = 0;
  pelt::Frame f;
  for (auto _ : state) {
    r.render(cam, f);
    pattern_ms += f.timings.pattern_ms;
  }
  state.counters["pattern_ms"] = pattern_ms / double(state.iterations());
}
BENCHMARK(BM_PatternPass)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
