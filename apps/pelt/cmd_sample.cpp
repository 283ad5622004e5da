// pelt sample [SCENE] -o points.ply: the scene's sampling points and tilts as a PLY point cloud.
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/progress.h>
#include <pelt/geometry/mesh.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/sampling/point_ply.h>
#include <pelt/sampling/preview.h>
#include <pelt/sampling/spacing.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/sampling/tilt.h>
#include <pelt/scene/scene_desc.h>
#include <pelt/scene/scene_objects.h>

#include "commands.h"

#include <chrono>
#include <cstdio>

namespace pelt::cli {

namespace {

struct SampleOptions {
  std::string scene, output, preview;
  std::vector<std::string> sets;
  bool ascii = false, stats = false, compare = false;
  float zoom = 1.0f, tilt_length = 0.0f;
  int size = 512;
};

// Names from the tables the scene parser reads (sampling/surface_points.h, sampling/tilt.h).
std::string method_name(SamplingMethod m) {
  return std::string(kSamplingMethodNames.name(m));
}
std::string mode_name(TiltMode m) {
  return std::string(kTiltModeNames.name(m));
}
// --compare: the sampler the scene does not use.
SamplingMethod other_method(SamplingMethod m) {
  return m == SamplingMethod::Random ? SamplingMethod::BlueNoise : SamplingMethod::Random;
}

void print_stats(const char* label, const SurfacePoints& pts, double area) {
  const SpacingStats s = spacing_stats(pts.position, area);
  std::printf(
      "%s nearest-neighbour distance: min %.4g, mean %.4g, max %.4g, cv %.3f; min / (2 r_max) = %.3f\n",
      label, s.min, s.mean, s.max, s.cv, s.relative_min);
}

// Both outputs are checked before the mesh is read and again after (when it is known as an
// input): extension, inputs, folders, missing folders; nothing is made.
void check_outputs(const SampleOptions& o) {
  check_output_file(o.output, {".ply"}, Replace::Yes);
  if (!o.preview.empty()) check_output_file(o.preview, {".png"}, Replace::Yes);
}

// --preview: the points on the mesh (random | blue noise with --compare); removes the point file
// when the picture cannot be written (all or nothing).
void write_preview(const SampleOptions& o, const SceneDesc& scene, const Mesh& mesh, const SurfacePoints& pts,
                   const SurfacePoints& other) {
  PointPreviewDesc pd;
  pd.width = pd.height = o.size;
  pd.azimuth_deg = scene.camera.azimuth_deg;
  pd.elevation_deg = scene.camera.elevation_deg;
  pd.zoom = o.zoom;
  pd.tilt_length = o.tilt_length;
  Image img = render_point_preview(mesh, pts, pd);
  if (o.compare) {
    const Image b = render_point_preview(mesh, other, pd);
    // Random on the left, blue noise on the right, whichever the scene chose.
    img = scene.sampling.method == SamplingMethod::Random ? side_by_side(img, b) : side_by_side(b, img);
  }
  try {
    write_png(o.preview, img);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(o.output, ec);  // all or nothing
    throw;
  }
}

// The scene's points as a render makes them: every object (transformed), its maps and its groom
// (scene/scene_objects.h).
SurfacePoints scene_points(const SceneDesc& scene, const SceneObjects& objects, const SamplingDesc& sampling,
                           const std::filesystem::path& scene_path, const ProgressRange& run) {
  const float nominal = scene.micropolygons.size * objects.mesh.bounds().length();
  return make_points(objects, sampling, scene.tilt, nominal, scene_path.string(), run);
}

// The scene's points and tilts, written as PLY and said on stdout.
SurfacePoints sample_and_write(const SampleOptions& o, const std::filesystem::path& scene_path,
                               const SceneDesc& scene, const SceneObjects& objects,
                               const ProgressRange& run) {
  const Mesh& mesh = objects.mesh;
  const auto t1 = std::chrono::steady_clock::now();
  SurfacePoints pts = scene_points(scene, objects, scene.sampling, scene_path, run.part(0, 0.85));
  run.at(0.9);
  const auto t2 = std::chrono::steady_clock::now();

  write_points_ply(o.output, pts, o.ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian,
                   "pelt sample " + scene_path.filename().string() + ": " +
                       method_name(scene.sampling.method) + " seed " + std::to_string(scene.sampling.seed) +
                       ", tilt " + mode_name(scene.tilt.mode));
  run.at(1.0);
  const double ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::printf(
      "sampled %zu points (%s, seed %llu) on %s%s (%zu triangles) in %.1f ms; tilt %s, elevation %g deg, "
      "jitter %g deg -> %s\n",
      pts.size(), method_name(scene.sampling.method).c_str(), (unsigned long long)scene.sampling.seed,
      scene.mesh.path.filename().string().c_str(),
      scene.objects.size() > 1 ? (" and " + std::to_string(scene.objects.size() - 1) + " more").c_str() : "",
      mesh.triangles.size(), ms, mode_name(scene.tilt.mode).c_str(), double(scene.tilt.elevation_deg),
      double(scene.tilt.jitter_deg), o.output.c_str());
  return pts;
}

void run_sample(const SampleOptions& o) {
  const std::filesystem::path scene_path =
      o.scene.empty() ? default_scene_path() : std::filesystem::path(o.scene);
  const SceneDesc scene = parse_scene(scene_path, o.sets);
  note_inputs(scene_inputs(scene, scene_path));
  check_outputs(o);
  if (!o.preview.empty() &&
      std::filesystem::weakly_canonical(o.preview) == std::filesystem::weakly_canonical(o.output))
    throw UsageError("--preview: names the same file as --output");
  const SceneObjects objects = load_objects(scene);
  const Mesh& mesh = objects.mesh;
  check_tilt_desc(mesh, scene.tilt, scene.mesh.path.string());

  // One bar for the whole run: sampling, tilts, the file (and the comparison and preview).
  const bool extra = o.compare || !o.preview.empty();
  Progress progress("sampling " + std::to_string(scene.sampling.count) + " points (" +
                        method_name(scene.sampling.method) + ")",
                    1000);
  const ProgressRange whole{&progress};
  const SurfacePoints pts =
      sample_and_write(o, scene_path, scene, objects, extra ? whole.part(0, 0.6) : whole);

  SurfacePoints other;
  if (o.compare) {
    SamplingDesc d = scene.sampling;
    d.method = other_method(d.method);
    other = scene_points(scene, objects, d, scene_path, whole.part(0.6, o.preview.empty() ? 1.0 : 0.85));
  }
  whole.at(0.85);
  if (o.stats) {
    const double area = mesh.surface_area();
    print_stats(method_name(scene.sampling.method).c_str(), pts, area);
    if (o.compare) print_stats(method_name(other_method(scene.sampling.method)).c_str(), other, area);
  }
  if (!o.preview.empty()) write_preview(o, scene, mesh, pts, other);
  whole.at(1.0);
  progress.finish();
}

void register_sample(CLI::App& app) {
  auto* sub =
      app.add_subcommand("sample", "Sample the scene's surface points and tilts and write them as PLY");
  static SampleOptions o;
  sub->add_option("SCENE", o.scene, "Scene file (default: the bundled bunny scene)");
  sub->add_option("-o,--output", o.output, "Output .ply point cloud (x y z nx ny nz tx ty tz)")->required();
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_flag("--ascii", o.ascii, "Write ASCII PLY instead of binary little-endian");
  sub->add_flag("--stats", o.stats, "Print nearest-neighbour spacing statistics");
  sub->add_option("--preview", o.preview,
                  "Also write a .png of the points on the mesh (orthographic, the scene "
                  "camera's azimuth and elevation)");
  sub->add_flag(
      "--compare", o.compare,
      "Also sample with the other method: --stats prints both, --preview shows random | blue noise");
  sub->add_option("--preview-size", o.size, "Preview width and height in pixels")
      ->check(CLI::Range(16, 8192));
  sub->add_option("--preview-zoom", o.zoom, "Preview magnification about the mesh's centre")
      ->check(CLI::Range(0.01, 1000.0));
  sub->add_option("--preview-tilts", o.tilt_length,
                  "Draw tilts as segments this long (fraction of the model's length; 0 = none)")
      ->check(CLI::Range(0.0, 1.0));
  add_common_options(*sub);
  sub->callback([] { run_sample(o); });
}
Registration reg(20, register_sample);

}  // namespace

}  // namespace pelt::cli
