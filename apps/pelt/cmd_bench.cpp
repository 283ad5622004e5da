// pelt bench [SCENE] [--frames N] [--width W --height H] [--threads N] [--json]: frames of a
// camera orbit, timed per stage, loading excluded; with shadow maps, the orbit again with shadows
// off.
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

// The medians of one orbit's frames.
struct Orbit {
  double total = 0, build = 0, surface = 0, pattern = 0, composite = 0;
  size_t micropolygons = 0;
  double fps() const { return total > 0 ? 1000.0 / total : 0; }
};

Orbit run_orbit(const BenchOptions& o, const Scene& scene, FrameRenderer& renderer) {
  std::vector<double> total, build, surface, pattern, composite;
  size_t mps = 0;
  const float az0 = scene.desc().camera.azimuth_deg;
  Frame f;  // one Frame reused for every frame of the orbit, as an interactive loop would
  for (int i = -1; i < o.frames; ++i) {  // frame -1 warms caches and buffers, not counted
    const float az = az0 + 360.0f * float(std::max(i, 0)) / float(std::max(o.frames, 1));
    const Camera cam = scene.orbit(az, o.width, o.height);
    renderer.render(cam, f);
    if (i < 0) continue;
    total.push_back(f.timings.total_ms), build.push_back(f.timings.build_ms),
        surface.push_back(f.timings.surface_ms);
    pattern.push_back(f.timings.pattern_ms), composite.push_back(f.timings.composite_ms);
    mps = std::max(mps, f.micropolygons);
  }
  return {median(total), median(build), median(surface), median(pattern), median(composite), mps};
}

// The shadow maps' part: how many the scene has, what building them took, and the orbit again
// with shadows off (the maps kept, so turning them back on costs nothing).
struct ShadowCost {
  int maps = 0;
  double build_ms = 0;
  Orbit off;
};

int shadow_maps(const Scene& scene) {
  int n = 0;
  for (const Light& l : scene.lights()) n += l.shadow != nullptr;
  return n;
}

void print_json(const BenchOptions& o, const fs::path& scene_path, const Scene& scene,
                const std::string& device, const Orbit& r, const ShadowCost& sh) {
  std::printf(
      "{\"scene\": \"%s\", \"backend\": \"%s\", \"device\": \"%s\", \"frames\": %d, \"width\": %d, "
      "\"height\": %d, \"threads\": %d, "
      "\"points\": %zu, \"micropolygons\": %zu, \"thresholds\": %zu, \"composite\": \"%s\", "
      "\"ms_per_frame\": %.3f, \"fps\": %.2f, \"stages\": {\"build\": %.3f, \"surface\": %.3f, "
      "\"pattern\": %.3f, \"composite\": %.3f}, \"shadows\": {\"maps\": %d, \"map_build_ms\": %.3f, "
      "\"ms_per_frame_off\": %.3f, \"fps_off\": %.2f, \"surface_off\": %.3f}}\n",
      scene_path.string().c_str(), o.backend.c_str(), device.c_str(), o.frames, o.width, o.height,
      thread_count(), scene.points().size(), r.micropolygons, scene.desc().pattern.thresholds.size(),
      std::string(kCompositeModeNames.name(scene.desc().composite)).c_str(), r.total, r.fps(), r.build,
      r.surface, r.pattern, r.composite, sh.maps, sh.build_ms, sh.off.total, sh.off.fps(), sh.off.surface);
}

void print_table(const BenchOptions& o, const fs::path& scene_path, const Scene& scene,
                 const std::string& device, const Orbit& r, const ShadowCost& sh) {
  std::printf("pelt bench: %s (backend %s: %s)\n", scene_path.string().c_str(), o.backend.c_str(),
              device.c_str());
  std::printf(
      "  %dx%d, %d frames of an orbit, %d threads, %zu points, up to %zu micropolygons, %zu thresholds, %s\n",
      o.width, o.height, o.frames, thread_count(), scene.points().size(), r.micropolygons,
      scene.desc().pattern.thresholds.size(), composite_label(scene.desc().composite).c_str());
  std::printf("  %-22s %10s\n", "stage", "median ms");
  std::printf("  %-22s %10.2f\n", "micropolygon build", r.build);
  std::printf("  %-22s %10.2f\n", "BTF (surface) pass", r.surface);
  std::printf("  %-22s %10.2f\n", "pattern pass", r.pattern);
  std::printf("  %-22s %10.2f\n", "composite", r.composite);
  std::printf("  %-22s %10.2f   (%.1f fps)\n", "total", r.total, r.fps());
  if (sh.maps > 0)
    std::printf("  %-22s %10.2f   (%.1f fps; %d shadow map%s, built once in %.1f ms)\n", "total, shadows off",
                sh.off.total, sh.off.fps(), sh.maps, sh.maps == 1 ? "" : "s", sh.build_ms);
  if (o.backend == "cpu")
    std::printf(
        "  (stages overlap: the surface pass runs alongside the prepass, the build and, per pixel, the\n"
        "   pattern pass; each stage's time is its own span, so they add up to more than the total)\n");
}

void run(const BenchOptions& o) {
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  const SceneDesc desc = parse_scene(scene_path, o.sets);
  Scene scene(desc);
  const auto renderer = make_frame_renderer(*kBackendNames.find(o.backend), scene);
  const std::string device = renderer->device();
  ShadowCost sh;
  sh.maps = shadow_maps(scene);
  sh.build_ms = scene.shadow_build_ms();
  const Orbit r = run_orbit(o, scene, *renderer);
  if (sh.maps > 0) {
    scene.set_shadows_enabled(false);
    sh.off = run_orbit(o, scene, *renderer);
    scene.set_shadows_enabled(true);
  } else {
    sh.off = r;
  }
  if (o.json)
    print_json(o, scene_path, scene, device, r, sh);
  else
    print_table(o, scene_path, scene, device, r, sh);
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
