// pelt render [SCENE] [-o OUT] [--frames START-END[xSTEP]] [--layers DIR] [--samples N]
//             [--precision half|float] [--metadata all|stable|none] [--video OUT.mp4] [--set key=value]...
//             [--backend cpu|gl]
#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/animation.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include "commands.h"
#include "render_output.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;

namespace pelt::cli {
namespace {

struct RenderOptions {
  std::string scene;
  std::string output = "pelt.png";
  std::string layers;
  std::vector<std::string> sets;
  int width = 0, height = 0;
  std::string backend = "cpu";
  std::string frames;  // "START-END[xSTEP]"; empty: the still camera
  int samples = 1;     // supersampling per axis
  std::string precision = "float";
  std::string metadata;  // all, stable or none; default: all for a still, stable for --frames
  std::string video;
  double fps = 24;
};

// What the run renders: the frame numbers (one 0 for the still camera) and each one's files.
struct Plan {
  std::vector<int> frames;
  std::vector<FrameFiles> files;
  std::vector<fs::path> all_outputs;
};

Plan plan_outputs(const RenderOptions& o, bool has_unit) {
  Plan p;
  const fs::path out = o.output;
  const int width = frame_placeholder_width(out);
  if (o.frames.empty()) {
    if (width > 0)
      throw UsageError("-o " + o.output + ": '#' numbers the frames of --frames START-END; give --frames");
    p.frames = {0};
  } else {
    const FrameRange r = parse_frame_range(o.frames);
    p.frames = r.frames();
    if (width == 0 && p.frames.size() > 1)
      throw UsageError("-o " + o.output +
                       ": a frame range needs '#' in the file name for the frame number "
                       "(out_####.png: frame 7 is out_0007.png)");
  }
  for (int f : p.frames) {
    FrameFiles ff;
    ff.output = o.frames.empty() ? out : frame_path(out, f);
    ff.layers = o.layers;
    if (!o.frames.empty() && width > 0)
      ff.suffix = "_" + frame_path(fs::path(std::string(size_t(width), '#')), f).string();
    p.files.push_back(ff);
    for (const fs::path& q : ff.all(has_unit, true)) p.all_outputs.push_back(q);
  }
  return p;
}

void check_outputs(const RenderOptions& o, const Plan& p) {
  const fs::path layers = o.layers;
  std::error_code ec;
  if (!layers.empty() && fs::exists(layers, ec) && !fs::is_directory(layers, ec))
    throw InputError(layers.string(), "exists and is not a folder (--layers names a folder)");
  for (const fs::path& q : p.all_outputs) {
    if (!layers.empty() && q.parent_path() == layers && !fs::exists(layers, ec)) {
      refuse_if_input(q);
      continue;  // the layers folder is made after the first render
    }
    check_output_file(q, {".png", ".exr"}, Replace::Yes);
  }
  if (!o.video.empty()) check_output_file(o.video, {".mp4", ".mov", ".mkv"}, Replace::Yes);
}

// FNV-1a, 64 bits, of the scene file: which scene, byte for byte, made the picture.
std::string scene_hash(const fs::path& scene) {
  uint64_t h = 1469598103934665603ull;
  for (char c : read_file(scene)) h = (h ^ uint8_t(c)) * 1099511628211ull;
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016" PRIx64, h);
  return buf;
}

ImageMetadata frame_metadata(const RenderOptions& o, const std::string& mode, const fs::path& scene,
                             const std::string& hash, const std::vector<std::string>& sets, int frame,
                             const Frame& f) {
  if (mode == "none") return {};
  std::string overrides;
  for (const std::string& s : sets) overrides += (overrides.empty() ? "" : " ") + s;
  ImageMetadata m{{"Software", std::string("pelt ") + PELT_VERSION},
                  {"pelt.scene", scene.string()},
                  {"pelt.scene_hash", hash},
                  {"pelt.overrides", overrides},
                  {"pelt.samples", std::to_string(o.samples)},
                  {"pelt.backend", o.backend}};
  if (frame > 0) m.emplace_back("pelt.frame", std::to_string(frame));
  if (mode == "all") {
    char buf[160];
    const FrameTimings& t = f.timings;
    std::snprintf(buf, sizeof buf, "total %.2f ms (surface %.2f, build %.2f, pattern %.2f, composite %.2f)",
                  t.total_ms, t.surface_ms, t.build_ms, t.pattern_ms, t.composite_ms);
    m.emplace_back("pelt.render_time", buf);
  }
  return m;
}

// The frames, one after another into one reused Frame. A frame's files are complete once
// written; a failure stops the run with the frames before it in place (a farm resumes from there)
// and nothing of the failed frame (docs/animation.md).
struct RenderContext {
  const RenderOptions& o;
  const Plan& plan;
  Scene& scene;
  FrameRenderer& renderer;
  std::string meta_mode, hash;
  std::vector<std::string> sets;
  fs::path scene_path;
};

double render_frames(const RenderContext& c, Frame& f, VideoWriter* video) {
  const RenderOptions& o = c.o;
  const SceneDesc& desc = c.scene.desc();
  const int W = desc.image.width * o.samples, H = desc.image.height * o.samples;
  const ExrPrecision precision = *kExrPrecisionNames.find(o.precision);
  const size_t n = c.plan.frames.size();
  std::optional<Progress> stage;
  if (!common().quiet)
    stage.emplace("rendering " + (n > 1 ? std::to_string(n) + " frames" : std::string("the frame")) + " (" +
                      std::to_string(desc.image.width) + "x" + std::to_string(desc.image.height) + ", " +
                      o.backend + ")",
                  n > 1 ? n : 0, Progress::Lines::End);
  double render_ms = 0;
  for (size_t i = 0; i < n; ++i) {
    const int frame = c.plan.frames[i];
    const Camera cam = frame == 0 ? c.scene.camera(W, H) : c.scene.frame_camera(frame, W, H);
    c.scene.set_lights_for_camera(cam);
    c.renderer.render(cam, f);
    render_ms += f.timings.total_ms;
    downsample_frame(f, o.samples);
    const ImageMetadata meta = frame_metadata(o, c.meta_mode, c.scene_path, c.hash, c.sets, frame, f);
    write_frame(c.plan.files[i], f, precision, meta);
    if (video) video->add(f.final);
    if (stage && n > 1) stage->advance();
  }
  if (video) video->finish();
  return render_ms;
}

void report(const RenderContext& c, const Frame& f, double render_ms, double wall_s) {
  const SceneDesc& desc = c.scene.desc();
  const std::string device = c.o.backend != "cpu" ? "; " + c.o.backend + ": " + c.renderer.device() : "";
  const size_t n = c.plan.frames.size();
  if (n > 1) {
    std::printf(
        "pelt: wrote %zu frames %s .. %s (%dx%d; render %.1f ms a frame, %.2f frames/s rendering; "
        "%.2f s in all, loading included%s)\n",
        n, c.plan.files.front().output.c_str(), c.plan.files.back().output.c_str(), f.final.width(),
        f.final.height(), render_ms / double(n), render_ms > 0 ? 1000.0 * double(n) / render_ms : 0.0, wall_s,
        device.c_str());
    return;
  }
  const FrameTimings& t = f.timings;
  std::printf(
      "pelt: wrote %s (%dx%d, %zu points, %zu micropolygons, %zu thresholds, %s; surface %.1f ms, "
      "build %.1f ms, pattern %.1f ms, composite %.1f ms, total %.1f ms%s)\n",
      c.plan.files[0].output.c_str(), f.final.width(), f.final.height(), c.scene.points().size(),
      f.micropolygons, desc.pattern.thresholds.size(), composite_label(desc.composite).c_str(), t.surface_ms,
      t.build_ms, t.pattern_ms, t.composite_ms, t.total_ms, device.c_str());
}

void run(const RenderOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  std::vector<std::string> sets = o.sets;
  if (o.width > 0) sets.push_back("image.width=" + std::to_string(o.width));
  if (o.height > 0) sets.push_back("image.height=" + std::to_string(o.height));
  const SceneDesc desc = parse_scene(scene_path, sets);
  if (std::max(desc.image.width, desc.image.height) * o.samples > 16384)
    throw UsageError("--samples " + std::to_string(o.samples) +
                     ": the supersampled frame would be over 16384 "
                     "pixels wide or high");
  // Every output is checked before the (possibly long) loading and render: a known format, an
  // existing folder, not a folder itself, and not one of the inputs (the mesh and BTF files are
  // known now; checked again once the renderer has read the unit's images).
  const Plan plan = plan_outputs(o, !desc.unit.path.empty());
  note_inputs(scene_inputs(desc, scene_path));
  check_outputs(o, plan);
  std::optional<VideoWriter> video;
  if (!o.video.empty()) video.emplace(o.video, o.fps);
  const std::string hash = scene_hash(scene_path);
  Scene scene(desc, !common().quiet);
  check_outputs(o, plan);
  const auto renderer = make_frame_renderer(*kBackendNames.find(o.backend), scene);  // --backend is checked
  const std::string meta_mode = !o.metadata.empty() ? o.metadata : o.frames.empty() ? "all" : "stable";
  const RenderContext c{o, plan, scene, *renderer, meta_mode, hash, sets, scene_path};
  Frame f;
  std::string ext = plan.files[0].output.extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  f.want_depth = f.want_normal = f.want_point_id = ext == ".exr";
  const double render_ms = render_frames(c, f, video ? &*video : nullptr);
  if (common().quiet) return;  // -q: nothing on either stream unless something goes wrong
  report(c, f, render_ms, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
}

void register_render(CLI::App& app) {
  static RenderOptions o;
  auto* sub = app.add_subcommand("render", "Render a scene (default: the bundled furry bunny) to PNG or EXR");
  sub->add_option("SCENE", o.scene, "Scene file (JSON); default: examples/bunny_fur.json");
  sub->add_option(
      "-o,--output", o.output,
      "Output image, .png or .exr (replaced if it exists); .exr holds every layer (final R,G,B,A, "
      "btf.*, pattern.*, coverage.Y, depth.Z). With --frames, '#'s take the frame number: out_####.png");
  sub->add_option(
      "--frames", o.frames,
      "Render frames START-END[xSTEP] of the scene's animation (e.g. 1-36, 1-36x2, 7), loading once");
  sub->add_option("--layers", o.layers,
                  "Also write each layer into this folder in -o's format (pattern, coverage, btf, final; "
                  "depth too for EXR; pattern.exr, unclamped, beside a PNG -o)");
  sub->add_option("--samples", o.samples,
                  "Supersampling: N x N samples a pixel (coverage gets N*N times the levels)")
      ->check(CLI::Range(1, 8));
  sub->add_option("--precision", o.precision, "EXR channels: half or float")
      ->check(CLI::IsMember({"half", "float"}))
      ->capture_default_str();
  sub->add_option(
         "--metadata", o.metadata,
         "Text metadata in the files: all (with timings; default for a still), stable (no timings, so "
         "equal inputs give equal bytes; default with --frames) or none")
      ->check(CLI::IsMember({"all", "stable", "none"}));
  sub->add_option("--video", o.video,
                  "Also encode the frames into this video (.mp4, .mov, .mkv) through ffmpeg");
  sub->add_option("--fps", o.fps, "Frame rate of --video")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_option("--width", o.width, "Image width (overrides image.width; 0 = the scene's)")
      ->check(CLI::Range(0, 16384));
  sub->add_option("--height", o.height, "Image height (overrides image.height; 0 = the scene's)")
      ->check(CLI::Range(0, 16384));
  add_backend_option(*sub, o.backend);
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(20, register_render);

}  // namespace
}  // namespace pelt::cli
