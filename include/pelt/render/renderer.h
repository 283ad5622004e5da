#pragma once
// Transitional: a Scene with its CPU renderer under the old name, for the subcommands in
// apps/pelt/ until they choose their backend with make_frame_renderer (scene/frame_renderer.h).
// Do not use it in new code: build a Scene (scene/scene.h) and hand it to a FrameRenderer.

#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

namespace pelt {

class Renderer {
 public:
  explicit Renderer(SceneDesc desc, bool show_progress = false)
      : scene_(std::move(desc), show_progress), cpu_(scene_) {}
  const Scene& scene() const { return scene_; }
  const SceneDesc& desc() const { return scene_.desc(); }
  const SurfacePoints& points() const { return scene_.points(); }
  Camera camera() const { return scene_.camera(); }
  Camera camera(int width, int height) const { return scene_.camera(width, height); }
  Camera orbit(float azimuth_deg, int width, int height) const {
    return scene_.orbit(azimuth_deg, width, height);
  }
  Frame render(const Camera& cam) { return cpu_.render(cam); }
  void render(const Camera& cam, Frame& frame) { cpu_.render(cam, frame); }

 private:
  Scene scene_;
  CpuRenderer cpu_;
};

}  // namespace pelt
