#pragma once
// The GLSL sources of the backend (src/gl/glsl/), compiled into the library by CMake.

#include <string_view>
#include <vector>

namespace pelt::gl {

struct GlslFile {
  const char* name;
  std::string_view text;
};
const std::vector<GlslFile>& glsl_files();

// The text of src/gl/glsl/<name>; PELT_CHECK fails for an unknown name.
std::string_view glsl(std::string_view name);

}  // namespace pelt::gl
