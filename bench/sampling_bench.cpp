// Surface sampling on the full Stanford bunny (69,451 faces): the random sampler (issue target:
// 10^6 points in under a second), blue noise by sample elimination, and tilt computation.
// Arguments: point count, worker threads (0 = all cores). With one thread the CPU time column is
// the whole cost, which stays meaningful on a busy machine; docs/sampling.md has the numbers.
#include <pelt/core/parallel.h>
#include <pelt/geometry/mesh.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/sampling/tilt.h>

#include <benchmark/benchmark.h>

namespace {

const pelt::Mesh& bunny() {
  static const pelt::Mesh m = pelt::load_mesh(PELT_DATA_DIR "/meshes/bunny_full.obj");
  return m;
}

// Samples range(0) points with range(1) threads (0 = all cores).
void sample_bunny(benchmark::State& state, pelt::SamplingMethod method) {
  pelt::SamplingDesc d;
  d.method = method;
  d.count = state.range(0);
  pelt::set_thread_count(int(state.range(1)));
  const pelt::Mesh& mesh = bunny();  // loaded outside the timing
  for (auto _ : state) {
    pelt::SurfacePoints p = pelt::sample_surface(mesh, d);
    benchmark::DoNotOptimize(p.position.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_SampleRandom(benchmark::State& state) {
  sample_bunny(state, pelt::SamplingMethod::Random);
}
BENCHMARK(BM_SampleRandom)
    ->ArgsProduct({{10230, 1000000}, {1, 0}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SampleBlueNoise(benchmark::State& state) {
  sample_bunny(state, pelt::SamplingMethod::BlueNoise);
}
BENCHMARK(BM_SampleBlueNoise)
    ->Args({10230, 1})
    ->Args({10230, 0})
    ->Args({100000, 1})
    ->Args({100000, 0})
    ->Args({1000000, 0})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ComputeTilts(benchmark::State& state) {
  pelt::SamplingDesc d;
  d.method = pelt::SamplingMethod::Random;
  d.count = state.range(0);
  pelt::set_thread_count(int(state.range(1)));
  pelt::SurfacePoints p = pelt::sample_surface(bunny(), d);
  pelt::TiltDesc t;
  t.mode = pelt::TiltMode::Toward;
  t.point = pelt::Vec3(0.0f, 0.1f, 0.0f);
  t.jitter_deg = 8;
  for (auto _ : state) {
    pelt::compute_tilts(bunny(), t, p);
    benchmark::DoNotOptimize(p.tilt.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ComputeTilts)
    ->ArgsProduct({{1000000}, {1, 0}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
