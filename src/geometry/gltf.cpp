// glTF: being written (see the geometry loaders task); until then glTF files are refused clearly.
#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>

namespace pelt {

Mesh parse_gltf(const std::string&, const std::string& file, const std::filesystem::path&) {
  throw InputError(file, "glTF meshes are not supported by this build yet");
}

}  // namespace pelt
