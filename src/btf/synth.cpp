#include <pelt/btf/synth.h>

#include <pelt/btf/lowpass.h>
#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/strands/strands.h>

#include <cstdio>

namespace pelt {

LowPassBtf synthesize_btf(const BtfSynthOptions& o, BtfSynthReport* report) {
  PELT_CHECK(o.k >= 1 && o.size >= o.k) << "K = " << o.k << ", size = " << o.size;
  PELT_CHECK(o.tile_size >= 0.0f) << "tile " << o.tile_size;
  const StrandPreset preset = parse_strand_preset(o.preset);
  const float tile = o.tile_size > 0.0f ? o.tile_size : patch_period(preset);
  const StrandPatch patch = make_patch(preset, o.seed, tile);
  const std::vector<HemiDirection> dirs = ubo2003_directions();
  LowPassBtf btf(dirs, dirs, o.k);

  StrandRenderOptions ro;
  ro.self_shadowing = o.self_shadowing;
  ro.fibre = o.fibre;
  ro.ground = true;  // a measured sample has its backing: the base shows between the fibres
  ro.ground_albedo = patch_statistics(preset).base_albedo;  // the acquisition's
  std::vector<StrandLight> lights;
  for (const HemiDirection& d : dirs) lights.push_back({d.vector(), Vec3(1.0f)});
  const StrandLighting lighting = light_strands(patch, lights, ro);

  Progress progress("rendering " + std::to_string(dirs.size()) + " x " + std::to_string(dirs.size()) + " " +
                        o.preset + " BTF images",
                    dirs.size());
  // One view at a time (the renderer is parallel inside): at most one view's images in memory.
  for (size_t v = 0; v < dirs.size(); ++v) {
    StrandCamera cam;
    cam.framing = StrandCamera::Framing::Tile;
    cam.view = dirs[v].vector();
    cam.width = cam.height = o.size;
    const std::vector<StrandImage> images = render_strands_multi(patch, cam, lighting, ro);
    PELT_CHECK(images.size() == dirs.size()) << images.size() << " images";
    for (size_t l = 0; l < images.size(); ++l) {
      const std::vector<Vec3> t = lowpass_image(images[l].rgba, o.k);
      for (int j = 0; j < o.k; ++j) {
        for (int i = 0; i < o.k; ++i) btf.set_sample(i, j, int(v), int(l), t[size_t(j) * o.k + i]);
      }
    }
    progress.advance();
  }
  progress.finish();
  char desc[256];
  std::snprintf(
      desc, sizeof desc,
      "synthesized: preset %s, seed %llu, tile %g strand units, %d x %d pixels per image, %s fibres, %s, "
      "low-pass K = %d",
      o.preset.c_str(), static_cast<unsigned long long>(o.seed), double(tile), o.size, o.size,
      fibre_model_name(o.fibre), o.self_shadowing ? "self-shadowing" : "no shadowing", o.k);
  btf.description = desc;
  if (report) {
    report->images = dirs.size() * dirs.size();
    report->raw_bytes = uint64_t(report->images) * uint64_t(o.size) * uint64_t(o.size) * 3;
  }
  return btf;
}

}  // namespace pelt
