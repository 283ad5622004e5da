#pragma once
// Shared by the tests of the GLSL ports of the CPU lookups (btf_port_test, env_port_test): the
// compute shader around a lookup, the queries packed as vec4 triples, the dispatch and
// read-back, and random query directions.

#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/core/rng.h>
#include <pelt/gl/objects.h>
#include <pelt/gl/tables.h>

#include "../../src/gl/glsl.h"
#include "../../src/gl/programs.h"

#include <string>
#include <vector>

namespace pelt::gl::port {

// A compute shader over common.glsl and shading.glsl (SHADE_BTF) that reads query i, vec4s
// (uv, 0, 0), (view, 0) and (`third`, 0), from binding `queries` and runs `body` with it as q,
// writing vec4 results[] at binding `results`. The source is kept in `*text`, which must outlive
// the program's compilation (the sources are views).
inline Program lookup_program(const std::string& name, const char* third, int queries, int results,
                              const std::string& body, std::string* text) {
  *text =
      "layout(local_size_x = 64) in;\n"
      "struct Query { vec4 uv_pad; vec4 view; vec4 " +
      std::string(third) + "; };\nlayout(std430, binding = " + std::to_string(queries) +
      ") readonly buffer Queries { Query queries[]; };\nlayout(std430, binding = " + std::to_string(results) +
      ") writeonly buffer Results { vec4 results[]; };\n"
      "uniform uint u_n;\n"
      "void main() {\n"
      "  uint i = gl_GlobalInvocationID.x;\n"
      "  if (i >= u_n) return;\n"
      "  Query q = queries[i];\n" +
      body + "}\n";
  return Program::compute(
      name,
      {{"common.glsl", glsl("common.glsl")}, {"shading.glsl", glsl("shading.glsl")}, {name + ".comp", *text}},
      {"SHADE_BTF"});
}

// Query i as three vec4s: (uv, 0, 0), (view, 0), (other, 0).
inline std::vector<float> pack_queries(const std::vector<Vec2>& uv, const std::vector<Vec3>& view,
                                       const std::vector<Vec3>& other) {
  std::vector<float> q;
  for (size_t i = 0; i < uv.size(); ++i) {
    q.insert(q.end(), {uv[i].x, uv[i].y, 0, 0, view[i].x, view[i].y, view[i].z, 0, other[i].x, other[i].y,
                       other[i].z, 0});
  }
  return q;
}

// Runs the program in use over `n` queries (64 a work group) and reads `floats` floats of results
// back from `out`.
inline std::vector<float> dispatch_and_read(const Buffer& out, size_t n, size_t floats, const char* what) {
  glDispatchCompute(GLuint((n + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> r(floats);
  glGetNamedBufferSubData(out.id(), 0, GLsizeiptr(r.size() * sizeof(float)), r.data());
  check_gl(what);
  return r;
}

// A random unit direction with z >= zmin (rejection sampling in the unit ball).
inline Vec3 random_dir(Rng& rng, float zmin = -1.0f) {
  for (;;) {
    const Vec3 d(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1);
    const float l = glm::length(d);
    if (l > 0.05f && l <= 1 && d.z / l >= zmin) return d / l;
  }
}

}  // namespace pelt::gl::port
#endif
