// The BTF lookup the shading pass makes per pixel: direction weights and the weighted sum.
#include <benchmark/benchmark.h>

#include <pelt/btf/btf.h>
#include <pelt/core/rng.h>

#include <vector>

namespace {

using namespace pelt;

LowPassBtf random_btf(int k) {
  LowPassBtf b(ubo2003_directions(), ubo2003_directions(), k);
  Rng r(1);
  for (float& v : b.data()) v = r.uniform();
  return b;
}

std::vector<Vec3> random_dirs(size_t n, uint64_t seed) {
  Rng r(seed);
  std::vector<Vec3> d(n);
  for (Vec3& v : d) {
    const float t = 0.5f * kPi * r.uniform(), f = 2 * kPi * r.uniform();
    v = Vec3(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t));
  }
  return d;
}

// A full lookup: view weights, light weights, texel weights and the sum (up to 36 samples).
void BM_BtfEval(benchmark::State& state) {
  const LowPassBtf b = random_btf(int(state.range(0)));
  const auto v = random_dirs(4096, 2), l = random_dirs(4096, 3);
  size_t i = 0;
  for (auto _ : state) {
    const Vec3 c = b.eval(Vec2(0.37f * float(i & 63), 0.11f * float(i & 127)), v[i & 4095], l[i & 4095]);
    benchmark::DoNotOptimize(c);
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_BtfEval)->Arg(1)->Arg(4);

// The weights of one hemisphere alone (triangle lookup in the grid).
void BM_BtfDirectionWeights(benchmark::State& state) {
  const LowPassBtf b = random_btf(1);
  const auto v = random_dirs(4096, 4);
  size_t i = 0;
  for (auto _ : state) {
    const DirWeights w = b.view_weights(v[i & 4095]);
    benchmark::DoNotOptimize(w);
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_BtfDirectionWeights);

// The sum alone, with the weights computed once (the split a renderer uses when view and light
// are constant over a region, e.g. a directional light and an orthographic camera on a plane).
void BM_BtfEvalPrecomputedWeights(benchmark::State& state) {
  const LowPassBtf b = random_btf(int(state.range(0)));
  const DirWeights vw = b.view_weights(Vec3(0.3f, 0.2f, 0.9f)), lw = b.light_weights(Vec3(-0.4f, 0.1f, 0.8f));
  size_t i = 0;
  for (auto _ : state) {
    const Vec3 c = b.eval(Vec2(0.013f * float(i & 1023), 0.007f * float(i & 511)), vw, lw);
    benchmark::DoNotOptimize(c);
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_BtfEvalPrecomputedWeights)->Arg(1)->Arg(4);

}  // namespace
