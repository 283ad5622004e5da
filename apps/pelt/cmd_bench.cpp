// pelt bench [SCENE] [--frames N] [--width W --height H] [--threads N] [--json]: frames of a
// camera orbit, timed per stage, loading excluded.
#include <pelt/core/parallel.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include "commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;

namespace pelt::cli {
namespace {

struct BenchOptions {
  std::string scene;
  std::vector<std::string> sets;
  int frames = 30;
  int width = 1024, height = 1024;
  bool json = false;
  std::string backend = "cpu";
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void run(const BenchOptions& o) {
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  const SceneDesc desc = parse_scene(scene_path, o.sets);
  const Scene scene(desc);
  // One Frame reused for every frame of the orbit, as an interactive loop would.
  const auto renderer = make_frame_renderer(*kBackendNames.find(o.backend), scene);
  const std::string device = renderer->device();
  std::vector<double> total, build, surface, pattern, composite;
  size_t mps = 0;
  const float az0 = desc.camera.azimuth_deg;
  Frame f;
  for (int i = -1; i < o.frames; ++i) {  // frame -1 warms caches and buffers, not counted
    const float az = az0 + 360.0f * float(std::max(i, 0)) / float(std::max(o.frames, 1));
    const Camera cam = scene.orbit(az, o.width, o.height);
    renderer->render(cam, f);
    if (i < 0) continue;
    total.push_back(f.timings.total_ms), build.push_back(f.timings.build_ms),
        surface.push_back(f.timings.surface_ms);
    pattern.push_back(f.timings.pattern_ms), composite.push_back(f.timings.composite_ms);
    mps = std::max(mps, f.micropolygons);
  }
  const double ms = median(total), fps = ms > 0 ? 1000.0 / ms : 0;
  const size_t K = desc.pattern.thresholds.size();
  if (o.json) {
    std::printf(
        "{\"scene\": \"%s\", \"backend\": \"%s\", \"device\": \"%s\", \"frames\": %d, \"width\": %d, "
        "\"height\": %d, "
        "\"threads\": %d, "
        "\"points\": %zu, \"micropolygons\": %zu, \"thresholds\": %zu, \"composite\": \"%s\", "
        "\"ms_per_frame\": %.3f, \"fps\": %.2f, \"stages\": {\"build\": %.3f, \"surface\": %.3f, "
        "\"pattern\": %.3f, \"composite\": %.3f}}\n",
        scene_path.string().c_str(), o.backend.c_str(), device.c_str(), o.frames, o.width, o.height,
        thread_count(), scene.points().size(), mps, K,
        std::string(kCompositeModeNames.name(desc.composite)).c_str(), ms, fps, median(build),
        median(surface), median(pattern), median(composite));
    return;
  }
  std::printf("pelt bench: %s (backend %s: %s)\n", scene_path.string().c_str(), o.backend.c_str(),
              device.c_str());
  std::printf(
      "  %dx%d, %d frames of an orbit, %d threads, %zu points, up to %zu micropolygons, %zu thresholds, %s\n",
      o.width, o.height, o.frames, thread_count(), scene.points().size(), mps, K,
      composite_label(desc.composite).c_str());
  std::printf("  %-22s %10s\n", "stage", "median ms");
  std::printf("  %-22s %10.2f\n", "micropolygon build", median(build));
  std::printf("  %-22s %10.2f\n", "BTF (surface) pass", median(surface));
  std::printf("  %-22s %10.2f\n", "pattern pass", median(pattern));
  std::printf("  %-22s %10.2f\n", "composite", median(composite));
  std::printf("  %-22s %10.2f   (%.1f fps)\n", "total", ms, fps);
  if (o.backend == "cpu")
    std::printf(
        "  (stages overlap: the surface pass runs alongside the prepass, the build and, per pixel, the\n"
        "   pattern pass; each stage's time is its own span, so they add up to more than the total)\n");
}

void register_bench(CLI::App& app) {
  static BenchOptions o;
  auto* sub = app.add_subcommand("bench", "Time frames of a camera orbit per stage (loading excluded)");
  sub->add_option("SCENE", o.scene, "Scene file (JSON); default: examples/bunny_fur.json");
  sub->add_option("--frames", o.frames, "Frames to time")->check(CLI::Range(1, 100000));
  sub->add_option("--width", o.width, "Image width")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o.height, "Image height")->check(CLI::Range(1, 16384));
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_flag("--json", o.json, "Print one JSON object");
  add_backend_option(*sub, o.backend);
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(70, register_bench);

}  // namespace
}  // namespace pelt::cli
