// PLY: being written (see the geometry loaders task); until then PLY files are refused clearly.
#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>

namespace pelt {

Mesh parse_ply(const std::string&, const std::string& file) {
  throw InputError(file, "PLY meshes are not supported by this build yet");
}

}  // namespace pelt
