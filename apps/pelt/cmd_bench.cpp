// pelt bench [SCENE] [--frames N] [--width W --height H] [--threads N] [--json]: frames of a
// camera orbit, timed per stage, loading excluded.
#include <pelt/core/parallel.h>
#include <pelt/io/scene.h>
#include <pelt/render/renderer.h>

#ifdef PELT_HAVE_GL
#include <pelt/gl/context.h>
#include <pelt/gl/gl_renderer.h>
#endif

#include "commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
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
  Renderer renderer(desc);
  // The backend: the CPU renderer, or the GL one fed from it (the same scene, points and settings).
  // One Frame reused for every frame of the orbit, as an interactive loop would.
  std::function<void(const Camera&, Frame&)> render = [&](const Camera& cam, Frame& f) {
    renderer.render(cam, f);
  };
  std::string device = "cpu";
#ifdef PELT_HAVE_GL
  std::unique_ptr<gl::GlContext> context;
  std::unique_ptr<gl::GlRenderer> gpu;
  if (o.backend == "gl") {
    context = std::make_unique<gl::GlContext>();  // "no OpenGL 4.x driver found: ..." where there is none
    gpu = std::make_unique<gl::GlRenderer>(gl::gl_scene(renderer));
    render = [&](const Camera& cam, Frame& f) { f = gpu->render(cam); };
    device = context->driver().renderer;
  }
#else
  if (o.backend == "gl")
    throw std::runtime_error(
        "this pelt was built without the OpenGL backend (--backend gl needs libepoxy-dev)");
#endif
  std::vector<double> total, build, surface, pattern, composite;
  size_t mps = 0;
  const float az0 = desc.camera.azimuth_deg;
  Frame f;
  for (int i = -1; i < o.frames; ++i) {  // frame -1 warms caches and buffers, not counted
    const float az = az0 + 360.0f * float(std::max(i, 0)) / float(std::max(o.frames, 1));
    const Camera cam = renderer.orbit(az, o.width, o.height);
    render(cam, f);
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
        thread_count(), renderer.points().size(), mps, K,
        desc.composite == CompositeMode::PerPixel ? "per_pixel" : "per_image", ms, fps, median(build),
        median(surface), median(pattern), median(composite));
    return;
  }
  std::printf("pelt bench: %s (backend %s: %s)\n", scene_path.string().c_str(), o.backend.c_str(),
              device.c_str());
  std::printf(
      "  %dx%d, %d frames of an orbit, %d threads, %zu points, up to %zu micropolygons, %zu thresholds, %s\n",
      o.width, o.height, o.frames, thread_count(), renderer.points().size(), mps, K,
      desc.composite == CompositeMode::PerPixel ? "per pixel" : "per image");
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
  sub->add_option("--backend", o.backend, "cpu or gl: OpenGL 4.3+, headless through EGL")
      ->check(CLI::IsMember({"cpu", "gl"}));
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(70, register_bench);

}  // namespace
}  // namespace pelt::cli
