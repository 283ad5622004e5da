#include <pelt/scene/viewer.h>

#include <stdexcept>

namespace pelt {
namespace {
ViewerFn& registered() {
  static ViewerFn fn = nullptr;
  return fn;
}
}  // namespace

ViewerRegistration::ViewerRegistration(ViewerFn fn) {
  registered() = fn;
}

bool have_viewer() {
  return registered() != nullptr;
}

void run_viewer(const ViewerOptions& options) {
  if (!registered())
    throw std::runtime_error(
        "this pelt was built without the viewer (it needs libepoxy-dev, libglfw3-dev and libimgui-dev: "
        "run scripts/setup.sh and rebuild)");
  registered()(options);
}

}  // namespace pelt
