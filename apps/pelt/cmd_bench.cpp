// pelt bench [SCENE] [--frames N] [--width W --height H] [--threads N] [--json]: frames of a
// camera orbit, timed per stage, loading excluded; with shadow maps, the orbit again with shadows
// off; with the bounce or the curved horizon, the orbit again with both off.
#include <pelt/core/parallel.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include "commands.h"
#include "render_output.h"

#include <pelt/core/image.h>

#include <algorithm>
#include <cmath>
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
  bool flicker = false;   // measure popping instead of time
  float step_deg = 0.5f;  // --flicker: the turntable's step per frame
  int samples = 1;        // --flicker: N x N samples a pixel, as pelt render --samples
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- --flicker: how much a slow turntable changes from frame to frame, against the bare body.

// Luminance of the sRGB-encoded colour, as a display shows it (Rec. 709 weights).
float display_luma(float r, float g, float b) {
  auto enc = [](float v) { return float(linear_to_srgb8(v)) / 255.0f; };
  return 0.2126f * enc(r) + 0.7152f * enc(g) + 0.0722f * enc(b);
}

// Per pixel luminance of `img` (RGBA) over `bg`.
std::vector<float> luma_over(const Image& img, const Vec4& bg) {
  const Image rgba = img.converted(4);
  std::vector<float> y(rgba.pixel_count());
  for (size_t i = 0; i < y.size(); ++i) {
    const float* p = rgba.data().data() + 4 * i;
    const float a = p[3];
    y[i] = display_luma(p[0] * a + bg.x * (1 - a), p[1] * a + bg.y * (1 - a), p[2] * a + bg.z * (1 - a));
  }
  return y;
}

struct FlickerStats {
  double mean = 0;  // mean |dY| over pixels and frame pairs
  double pops = 0;  // fraction of pixel changes above 0.1 (a tenth of the display's range)
  void add(const std::vector<float>& a, const std::vector<float>& b) {
    for (size_t i = 0; i < a.size(); ++i) {
      const double d = std::abs(double(a[i]) - double(b[i]));
      mean += d, pops += d > 0.1 ? 1 : 0;
    }
  }
  void normalize(size_t samples) { mean /= double(samples), pops /= double(samples); }
};

// The fur's change and the bare body's (the surface layer alone: the same motion, no strands)
// over `frames` frames of a turntable turning `step_deg` a frame, with views selected `select`.
std::pair<FlickerStats, FlickerStats> measure_flicker(const BenchOptions& o, const fs::path& scene_path,
                                                      const std::string& select) {
  std::vector<std::string> sets = o.sets;
  sets.push_back("unit.select=" + select);
  const SceneDesc desc = parse_scene(scene_path, sets);
  const Scene scene(desc);
  const auto renderer = make_frame_renderer(*kBackendNames.find(o.backend), scene);
  FlickerStats fur, body;
  std::vector<float> prev_fur, prev_body;
  Frame f;
  for (int i = 0; i <= o.frames; ++i) {
    const float az = desc.camera.azimuth_deg + o.step_deg * float(i);
    renderer->render(scene.orbit(az, o.width * o.samples, o.height * o.samples), f);
    downsample_frame(f, o.samples);
    std::vector<float> y_fur = luma_over(f.final, desc.image.background);
    std::vector<float> y_body = luma_over(f.surface, desc.image.background);
    if (i > 0) fur.add(prev_fur, y_fur), body.add(prev_body, y_body);
    prev_fur = std::move(y_fur), prev_body = std::move(y_body);
  }
  const size_t n = size_t(o.frames) * size_t(o.width) * size_t(o.height);
  fur.normalize(n), body.normalize(n);
  return {fur, body};
}

void run_flicker(const BenchOptions& o) {
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  const auto [nearest, body] = measure_flicker(o, scene_path, "nearest");
  const auto blend = measure_flicker(o, scene_path, "blend").first;
  if (o.json) {
    std::printf(
        "{\"scene\": \"%s\", \"frames\": %d, \"step_deg\": %.3f, \"width\": %d, \"height\": %d, \"samples\": "
        "%d, "
        "\"body\": {\"mean\": %.6f, \"pops\": %.6f}, \"nearest\": {\"mean\": %.6f, \"pops\": %.6f, "
        "\"ratio\": %.4f}, \"blend\": {\"mean\": %.6f, \"pops\": %.6f, \"ratio\": %.4f}}\n",
        scene_path.string().c_str(), o.frames, o.step_deg, o.width, o.height, o.samples, body.mean, body.pops,
        nearest.mean, nearest.pops, nearest.mean / body.mean, blend.mean, blend.pops, blend.mean / body.mean);
    return;
  }
  std::printf(
      "pelt bench --flicker: %s, %dx%d (%d x %d samples), %d frames of a turntable at %.2f deg a frame\n",
      scene_path.string().c_str(), o.width, o.height, o.samples, o.samples, o.frames, o.step_deg);
  std::printf("  %-16s %14s %12s %18s\n", "", "mean |dY|", "pops >0.1", "vs the bare body");
  std::printf("  %-16s %14.5f %12.5f %18s\n", "bare body", body.mean, body.pops, "1.00");
  std::printf("  %-16s %14.5f %12.5f %18.2f\n", "fur, nearest", nearest.mean, nearest.pops,
              nearest.mean / body.mean);
  std::printf("  %-16s %14.5f %12.5f %18.2f\n", "fur, blend", blend.mean, blend.pops, blend.mean / body.mean);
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
  // The orbit again with the fur's opacity maps off (when the scene has any).
  int fur_maps = 0;
  double fur_build_ms = 0;
  Orbit fur_off;
  // The orbit again with the bounce and the curved horizon off (when the scene has either).
  bool light_terms = false;
  Orbit light_terms_off;
};

int shadow_maps(const Scene& scene) {
  int n = 0;
  for (const Light& l : scene.lights()) n += l.shadow != nullptr;
  return n;
}

int fur_maps(const Scene& scene) {
  int n = 0;
  for (const Light& l : scene.lights()) n += l.shadow && l.shadow->fur();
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
      "\"ms_per_frame_off\": %.3f, \"fps_off\": %.2f, \"surface_off\": %.3f, \"fur_maps\": %d, "
      "\"fur_build_ms\": %.3f, \"ms_per_frame_fur_off\": %.3f}, \"bounce_build_ms\": %.3f, "
      "\"ms_per_frame_bounce_horizon_off\": %.3f}\n",
      scene_path.string().c_str(), o.backend.c_str(), device.c_str(), o.frames, o.width, o.height,
      thread_count(), scene.points().size(), r.micropolygons, scene.desc().pattern.thresholds.size(),
      std::string(kCompositeModeNames.name(scene.desc().composite)).c_str(), r.total, r.fps(), r.build,
      r.surface, r.pattern, r.composite, sh.maps, sh.build_ms, sh.off.total, sh.off.fps(), sh.off.surface,
      sh.fur_maps, sh.fur_build_ms, sh.fur_maps > 0 ? sh.fur_off.total : r.total, scene.bounce_build_ms(),
      sh.light_terms ? sh.light_terms_off.total : r.total);
}

void print_table(const BenchOptions& o, const fs::path& scene_path, const Scene& scene,
                 const std::string& device, const Orbit& r, const ShadowCost& sh) {
  std::printf("pelt bench: %s (backend %s: %s)\n", scene_path.string().c_str(), o.backend.c_str(),
              device.c_str());
  std::printf(
      "  %dx%d, %d frames of an orbit, %d threads, %zu points, up to %zu micropolygons, %zu thresholds, %s\n",
      o.width, o.height, o.frames, thread_count(), scene.points().size(), r.micropolygons,
      scene.desc().pattern.thresholds.size(), composite_label(scene.desc().composite).c_str());
  std::printf("  %-26s %10s\n", "stage", "median ms");
  std::printf("  %-26s %10.2f\n", "micropolygon build", r.build);
  std::printf("  %-26s %10.2f\n", "BTF (surface) pass", r.surface);
  std::printf("  %-26s %10.2f\n", "pattern pass", r.pattern);
  std::printf("  %-26s %10.2f\n", "composite", r.composite);
  std::printf("  %-26s %10.2f   (%.1f fps)\n", "total", r.total, r.fps());
  if (sh.maps > 0)
    std::printf("  %-26s %10.2f   (%.1f fps; %d shadow map%s, built once in %.1f ms)\n", "total, shadows off",
                sh.off.total, sh.off.fps(), sh.maps, sh.maps == 1 ? "" : "s", sh.build_ms);
  if (sh.fur_maps > 0)
    std::printf("  %-26s %10.2f   (%.1f fps; %d fur opacity map%s, made in %.1f ms)\n",
                "total, fur shadows off", sh.fur_off.total, sh.fur_off.fps(), sh.fur_maps,
                sh.fur_maps == 1 ? "" : "s", sh.fur_build_ms);
  if (sh.light_terms)
    std::printf("  %-26s %10.2f   (%.1f fps; the bounce gathered once with the lights in %.1f ms)\n",
                "total, bounce+horizon off", sh.light_terms_off.total, sh.light_terms_off.fps(),
                scene.bounce_build_ms());
  if (o.backend == "cpu")
    std::printf(
        "  (stages overlap: the surface pass runs alongside the prepass, the build and, per pixel, the\n"
        "   pattern pass; each stage's time is its own span, so they add up to more than the total)\n");
}

void run(const BenchOptions& o) {
  if (o.flicker) return run_flicker(o);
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
  sh.fur_maps = fur_maps(scene);
  sh.fur_build_ms = scene.fur_shadow_build_ms();
  if (sh.fur_maps > 0) {
    scene.set_fur_shadows(false);
    sh.fur_off = run_orbit(o, scene, *renderer);
    scene.set_fur_shadows(true);
  }
  sh.light_terms = !scene.bounce().empty() || !scene.horizon_lift().empty();
  if (sh.light_terms) {
    const bool bounce = scene.desc().bounce.enabled, horizon = scene.desc().btf.curved_horizon;
    scene.set_bounce_enabled(false);
    scene.set_curved_horizon(false);
    sh.light_terms_off = run_orbit(o, scene, *renderer);
    scene.set_bounce_enabled(bounce);
    scene.set_curved_horizon(horizon);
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
  sub->add_flag("--flicker", o.flicker,
                "Measure popping instead: mean frame-to-frame luminance change of a slow turntable, fur with "
                "nearest and with blended views, against the bare body's");
  sub->add_option("--samples", o.samples, "--flicker: N x N samples a pixel, as pelt render --samples")
      ->check(CLI::Range(1, 8));
  sub->add_option("--step-deg", o.step_deg, "--flicker: the turntable's turn per frame")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str();
  add_backend_option(*sub, o.backend);
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(70, register_bench);

}  // namespace
}  // namespace pelt::cli
