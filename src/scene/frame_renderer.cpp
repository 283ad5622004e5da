#include <pelt/scene/frame_renderer.h>

#include <pelt/scene/cpu_renderer.h>

#include <array>
#include <stdexcept>

namespace pelt {
namespace {

// Factories by backend; the CPU's is always there.
std::array<FrameRendererFactory, kBackendNames.entries.size()>& factories() {
  static std::array<FrameRendererFactory, kBackendNames.entries.size()> f{
      [](const Scene& s) -> std::unique_ptr<FrameRenderer> { return std::make_unique<CpuRenderer>(s); }};
  return f;
}

}  // namespace

BackendRegistration::BackendRegistration(Backend backend, FrameRendererFactory factory) {
  factories()[size_t(backend)] = factory;
}

std::unique_ptr<FrameRenderer> make_frame_renderer(Backend backend, const Scene& scene) {
  const FrameRendererFactory f = factories()[size_t(backend)];
  if (!f)
    throw std::runtime_error("this pelt was built without the OpenGL backend (--backend " +
                             std::string(kBackendNames.name(backend)) + " needs libepoxy-dev)");
  return f(scene);
}

}  // namespace pelt
