#pragma once
// The GL backend as a frame renderer (scene/frame_renderer.h): a GlRenderer fed from a Scene.
// Before each frame it takes the scene's parameters (micropolygons, thresholds, composite,
// lights, tint tolerance) and, when the scene's revisions say so, uploads its points or its
// surface and body meshes again; so the viewer, which edits the Scene, and `pelt render
// --backend gl`, which does not, draw the same state the CPU backend would.

#include <pelt/gl/context.h>
#include <pelt/gl/gl_renderer.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>

#include <memory>

namespace pelt::gl {

class GlFrameRenderer final : public FrameRenderer {
 public:
  // With its own headless context (GlContext; throws GlUnavailable where there is no driver).
  explicit GlFrameRenderer(const Scene& scene);
  // With the context current on this thread (the viewer's window), which must outlive it.
  struct CurrentContext {};
  GlFrameRenderer(const Scene& scene, CurrentContext);
  ~GlFrameRenderer() override;

  using FrameRenderer::render;
  // Renders and reads back the layers (GlRenderer::render).
  void render(const Camera& cam, Frame& frame) override;
  // Renders without reading back (GlRenderer::draw), for a window that presents the result.
  void draw(const Camera& cam, FrameTimings* timings = nullptr, bool finish = true);
  std::string device() const override { return device_; }
  GlRenderer& gpu() { return *gpu_; }

 private:
  void sync();

  const Scene& scene_;
  std::unique_ptr<GlContext> context_;  // before gpu_: destroyed after it
  std::unique_ptr<GlRenderer> gpu_;
  Scene::Revisions seen_;
  std::string device_;
};

}  // namespace pelt::gl
