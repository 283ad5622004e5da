#include <pelt/gl/gl_frame_renderer.h>
#ifdef PELT_HAVE_VIEWER
#include <pelt/gl/viewer.h>
#endif

namespace pelt::gl {

GlFrameRenderer::GlFrameRenderer(const Scene& scene)
    : scene_(scene), context_(std::make_unique<GlContext>()) {
  gpu_ = std::make_unique<GlRenderer>(gl_scene(scene_));
  seen_ = scene_.revisions();
  device_ = context_->driver().renderer;
}

GlFrameRenderer::GlFrameRenderer(const Scene& scene, CurrentContext) : scene_(scene) {
  gpu_ = std::make_unique<GlRenderer>(gl_scene(scene_));
  seen_ = scene_.revisions();
  device_ = current_driver().renderer;
}

GlFrameRenderer::~GlFrameRenderer() = default;

void GlFrameRenderer::sync() {
  GlScene& s = gpu_->scene();
  s.micropolygons = scene_.micropolygons();
  s.pattern = scene_.pattern();
  s.composite = scene_.desc().composite;
  s.tint_depth_tolerance = scene_.tint_depth_tolerance();
  const Scene::Revisions& now = scene_.revisions();
  if (now.lights != seen_.lights) {
    s.lights = scene_.lights();
    s.environment = scene_.environment();
    s.env_response = scene_.env_response();
  }
  if (now.points != seen_.points) {
    const SurfacePoints& p = scene_.points();
    s.positions = p.position, s.normals = p.normal, s.tilts = p.tilt;
    s.uvs.clear();
    if (p.has_uv) s.uvs = p.uv;
    s.scales = p.scale, s.tints = p.tint;
    s.bounce = point_bounce(scene_);
    gpu_->points_changed();
  }
  if (now.geometry != seen_.geometry) {
    s.surface = scene_.surface_geometry();
    s.body = scene_.body_geometry();
    gpu_->geometry_changed();
  }
  seen_ = now;
}

void GlFrameRenderer::render(const Camera& cam, Frame& frame) {
  sync();
  frame = gpu_->render(cam);
}

void GlFrameRenderer::draw(const Camera& cam, FrameTimings* timings, bool finish) {
  sync();
  gpu_->draw(cam, timings, finish);
}

namespace {
#ifdef PELT_HAVE_VIEWER
// Here, in the object the link anchor keeps (src/gl/CMakeLists.txt), so the viewer comes with the
// backend into every program that links the GL module.
const ViewerRegistration viewer_registration(&run_viewer);
#endif
const BackendRegistration registration(Backend::Gl, [](const Scene& s) -> std::unique_ptr<FrameRenderer> {
  return std::make_unique<GlFrameRenderer>(s);
});
}  // namespace

}  // namespace pelt::gl

// Referenced from the link line of everything that links pelt_gl (src/gl/CMakeLists.txt), so the
// static library's member holding the registration above is always linked in.
extern "C" const int pelt_gl_backend_anchor = 1;
