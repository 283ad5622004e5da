#include "glsl.h"

#include <pelt/core/error.h>

namespace pelt::gl {

std::string_view glsl(std::string_view name) {
  for (const GlslFile& f : glsl_files())
    if (name == f.name) return f.text;
  PELT_CHECK(false) << "no GLSL source named " << name;
  return {};
}

}  // namespace pelt::gl
