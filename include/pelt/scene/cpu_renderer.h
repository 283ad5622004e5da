#pragma once
// The CPU backend: a frame of a Scene through the passes of render/, on the CPU's cores
// (docs/design.md's data flow):
//
//   surface pass (BTF shading of the mesh, or of its offset surface) → depth prepass
//   → micropolygons built for the camera → pattern pass (K thresholds, order-free)
//   → composite (per pixel, or per image with per-micropolygon tints).
//
// A scene with a unit and no BTF renders the pattern alone (white surface); one with a BTF and
// no unit renders the surface alone; one with neither renders the mesh with Lambert shading.
// The renderer keeps the per-frame buffers and the surface shader (rebuilt when the scene's
// lights change); everything else it reads from the scene each frame.

#include <pelt/raster/camera.h>
#include <pelt/raster/mesh_raster.h>
#include <pelt/render/composite.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/pattern_pass.h>
#include <pelt/render/surface_pass.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pelt {

class CpuRenderer final : public FrameRenderer {
 public:
  explicit CpuRenderer(const Scene& scene);
  ~CpuRenderer() override;

  using FrameRenderer::render;
  void render(const Camera& cam, Frame& frame) override;
  std::string device() const override { return "cpu"; }

 private:
  void make_shader();
  void render_extra_layers(const Camera& cam, const DepthImage* prepass, Frame& f);

  const Scene& scene_;
  std::unique_ptr<SurfaceShader> shader_;
  uint64_t lights_revision_ = 0;
  std::unique_ptr<ViewSelector> selector_;
  // Per-frame buffers.
  std::vector<Micropolygon> mps_;
  PatternScratch pattern_scratch_;
  MeshRasterScratch mesh_scratch_;
  MeshRasterScratch prepass_scratch_;  // its own: the prepass runs alongside the surface pass
  DepthImage prepass_;
  DepthImage surface_depth_;
  UnitSupports supports_;
  LocalMean local_mean_;  // its buffers kept from frame to frame
};

}  // namespace pelt
