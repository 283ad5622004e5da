// The GLSL port of the BTF lookup (shading.glsl) against LowPassBtf on the CPU.
#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/btf/btf.h>
#include <pelt/core/rng.h>
#include <pelt/gl/objects.h>
#include <pelt/gl/tables.h>

#include "../../src/gl/glsl.h"
#include "../../src/gl/programs.h"

namespace pelt::gl {
namespace {

const char* kEvalComp = R"(
layout(local_size_x = 64) in;
struct Query { vec4 uv_pad; vec4 view; vec4 light; };
layout(std430, binding = 7) readonly buffer Queries { Query queries[]; };
layout(std430, binding = 8) writeonly buffer Results { vec4 results[]; };
uniform uint u_n;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  Query q = queries[i];
  results[i] = vec4(btf_eval(q.uv_pad.xy, view_weights(q.view.xyz), light_weights(q.light.xyz)), 0.0);
}
)";

// Evaluates the BTF at the queries on the GPU.
std::vector<Vec3> gpu_eval(const LowPassBtf& btf, const std::vector<Vec2>& uv, const std::vector<Vec3>& view,
                           const std::vector<Vec3>& light) {
  Program p = Program::compute("btf eval",
                               {{"common.glsl", glsl("common.glsl")},
                                {"shading.glsl", glsl("shading.glsl")},
                                {"eval.comp", kEvalComp}},
                               {"SHADE_BTF"});
  const BtfTables tables = btf_tables(btf);
  std::vector<float> q;
  for (size_t i = 0; i < uv.size(); ++i) {
    q.insert(q.end(), {uv[i].x, uv[i].y, 0, 0, view[i].x, view[i].y, view[i].z, 0, light[i].x, light[i].y,
                       light[i].z, 0});
  }
  Buffer bt = make_buffer(), bh = make_buffer(), bq = make_buffer(), br = make_buffer();
  buffer_data(bt, btf.data());
  buffer_data(bh, tables.words);
  buffer_data(bq, q);
  buffer_data(br, uv.size() * 16, nullptr);
  p.use();
  glUniform1ui(p.uniform("u_n"), GLuint(uv.size()));
  set_btf_uniforms(p, btf, tables, 1.0f);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, bt.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, bh.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, bq.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, br.id());
  glDispatchCompute(GLuint((uv.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> r(uv.size() * 4);
  glGetNamedBufferSubData(br.id(), 0, GLsizeiptr(r.size() * sizeof(float)), r.data());
  check_gl("btf eval");
  std::vector<Vec3> out;
  for (size_t i = 0; i < uv.size(); ++i) out.emplace_back(r[4 * i], r[4 * i + 1], r[4 * i + 2]);
  return out;
}

// A BTF with random values on the given sampling.
LowPassBtf random_btf(std::vector<HemiDirection> views, std::vector<HemiDirection> lights, int k,
                      uint64_t seed) {
  LowPassBtf b(std::move(views), std::move(lights), k);
  Rng rng(seed);
  for (float& v : b.data()) v = rng.uniform();
  return b;
}

Vec3 random_dir(Rng& rng, float zmin) {
  for (;;) {
    const Vec3 d(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1);
    const float l = glm::length(d);
    if (l > 0.05f && l <= 1 && d.z / l >= zmin) return d / l;
  }
}

void compare(const LowPassBtf& btf, uint64_t seed, float tol) {
  Rng rng(seed);
  std::vector<Vec2> uv;
  std::vector<Vec3> view, light;
  for (int i = 0; i < 4000; ++i) {
    uv.emplace_back(rng.uniform() * 6 - 3, rng.uniform() * 6 - 3);
    // Views all over the sphere (below the horizon clamps), lights down to slightly below it.
    view.push_back(random_dir(rng, -1.0f));
    light.push_back(random_dir(rng, -0.1f));
  }
  // Exactly on the samples too (weight 1 there).
  for (const HemiDirection& d : btf.views()) {
    uv.emplace_back(0.3f, 0.7f);
    view.push_back(d.vector());
    light.push_back(btf.lights()[size_t(rng.below(uint32_t(btf.light_count())))].vector());
  }
  const std::vector<Vec3> gpu = gpu_eval(btf, uv, view, light);
  float worst = 0;
  for (size_t i = 0; i < uv.size(); ++i) {
    const Vec3 cpu = btf.eval(uv[i], view[i], light[i]);
    const float d = glm::length(cpu - gpu[i]);
    worst = std::max(worst, d);
    ASSERT_LE(d, tol) << "query " << i << " view " << view[i].x << "," << view[i].y << "," << view[i].z
                      << " light " << light[i].x << "," << light[i].y << "," << light[i].z << " cpu " << cpu.x
                      << " gpu " << gpu[i].x;
  }
  std::printf("BTF lookup, %zu queries: largest |cpu - gpu| = %.2g\n", uv.size(), worst);
}

}  // namespace

TEST(GlBtfPort, MatchesTheCpuLookupOnUbo2003Sampling) {
  PELT_REQUIRE_GL();
  compare(random_btf(ubo2003_directions(), ubo2003_directions(), 1, 1), 11, 2e-4f);
  compare(random_btf(ubo2003_directions(), ubo2003_directions(), 4, 2), 12, 2e-4f);
}

TEST(GlBtfPort, MatchesOnSmallAndDegenerateSamplings) {
  PELT_REQUIRE_GL();
  const std::vector<HemiDirection> one{{0, 0}};
  const std::vector<HemiDirection> line{{0, 0}, {30, 0}, {60, 0}, {60, 180}};
  const std::vector<HemiDirection> few{{0, 0}, {40, 0}, {40, 120}, {40, 240}, {80, 60}};
  compare(random_btf(one, few, 2, 3), 13, 2e-4f);
  compare(random_btf(line, one, 1, 4), 14, 2e-4f);
  compare(random_btf(few, line, 3, 5), 15, 2e-4f);
}

}  // namespace pelt::gl
#endif
