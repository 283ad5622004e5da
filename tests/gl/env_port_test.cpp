// The GLSL port of the environment lookups (shading.glsl: env_irradiance, env_response) against
// Environment::irradiance and BtfEnvResponse::eval on the CPU. The response is the same sums
// (relative 1e-4); the irradiance goes through atan and acos, which llvmpipe rounds a little
// differently (relative 1e-3).
#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/btf/env_response.h>
#include <pelt/core/rng.h>
#include <pelt/gl/objects.h>
#include <pelt/gl/tables.h>
#include <pelt/render/environment.h>

#include "../../src/gl/glsl.h"
#include "../../src/gl/programs.h"

#include <cstdio>

namespace pelt::gl {
namespace {

const char* kEnvComp = R"(
layout(local_size_x = 64) in;
struct Query { vec4 uv_pad; vec4 view; vec4 n; };
layout(std430, binding = 2) readonly buffer Queries { Query queries[]; };
layout(std430, binding = 3) writeonly buffer Results { vec4 results[]; };
uniform uint u_n;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  Query q = queries[i];
  vec3 a, d;
  env_response(q.uv_pad.xy, view_weights(q.view.xyz), a, d);
  results[3u * i] = vec4(a, 0.0);
  results[3u * i + 1u] = vec4(d, 0.0);
  results[3u * i + 2u] = vec4(env_irradiance(q.n.xyz), 0.0);
}
)";

Vec3 random_dir(Rng& rng) {
  for (;;) {
    const Vec3 d(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1);
    const float l = glm::length(d);
    if (l > 0.05f && l <= 1) return d / l;
  }
}

}  // namespace

TEST(GlEnvPort, MatchesTheCpuResponseAndIrradiance) {
  PELT_REQUIRE_GL();
  // A random K = 3 BTF on the UBO2003 sampling and a sky with a tilted up.
  LowPassBtf btf(ubo2003_directions(), ubo2003_directions(), 3);
  Rng rng(21);
  for (float& v : btf.data()) v = rng.uniform();
  const BtfEnvResponse resp(btf);
  LightDesc sky;
  sky.type = LightType::Environment;
  sky.environment = EnvironmentKind::Sky;
  sky.zenith = Vec3(0.2f, 0.4f, 1.0f), sky.horizon = Vec3(0.9f, 0.7f, 0.5f),
  sky.ground = Vec3(0.05f, 0.1f, 0.02f);
  const Environment env({sky}, {nullptr}, glm::normalize(Vec3(0.1f, 1.0f, -0.3f)));

  std::vector<Vec2> uv;
  std::vector<Vec3> view, normal;
  for (int i = 0; i < 4000; ++i) {
    uv.emplace_back(rng.uniform() * 6 - 3, rng.uniform() * 6 - 3);
    view.push_back(random_dir(rng));
    normal.push_back(random_dir(rng));
  }
  normal[0] = env.up(), normal[1] = -env.up(), normal[2] = -env.forward();  // poles and the seam

  Program p = Program::compute(
      "env eval",
      {{"common.glsl", glsl("common.glsl")}, {"shading.glsl", glsl("shading.glsl")}, {"env.comp", kEnvComp}},
      {"SHADE_BTF"});
  const BtfTables tables = btf_tables(btf);
  std::vector<float> q;
  for (size_t i = 0; i < uv.size(); ++i)
    q.insert(q.end(), {uv[i].x, uv[i].y, 0, 0, view[i].x, view[i].y, view[i].z, 0, normal[i].x, normal[i].y,
                       normal[i].z, 0});
  Buffer bh = make_buffer(), br = make_buffer(), bq = make_buffer(), bo = make_buffer();
  buffer_data(bh, tables.words);
  buffer_data(br, resp.data());
  buffer_data(bq, q);
  buffer_data(bo, uv.size() * 48, nullptr);
  Texture map = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(map.id(), 1, GL_RGBA32F, Environment::kMapWidth, Environment::kMapHeight);
  std::vector<float> rgba;
  for (size_t i = 0; i + 2 < env.map().size(); i += 3)
    rgba.insert(rgba.end(), {env.map()[i], env.map()[i + 1], env.map()[i + 2], 1.0f});
  glTextureSubImage2D(map.id(), 0, 0, 0, Environment::kMapWidth, Environment::kMapHeight, GL_RGBA, GL_FLOAT,
                      rgba.data());
  p.use();
  glUniform1ui(p.uniform("u_n"), GLuint(uv.size()));
  set_btf_uniforms(p, btf, tables, 1.0f);
  glUniform3f(p.uniform("u_env_up"), env.up().x, env.up().y, env.up().z);
  glUniform3f(p.uniform("u_env_forward"), env.forward().x, env.forward().y, env.forward().z);
  glUniform3f(p.uniform("u_env_right"), env.right().x, env.right().y, env.right().z);
  glBindTextureUnit(3, map.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, bh.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, br.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, bq.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, bo.id());
  glDispatchCompute(GLuint((uv.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> r(uv.size() * 12);
  glGetNamedBufferSubData(bo.id(), 0, GLsizeiptr(r.size() * sizeof(float)), r.data());
  check_gl("env eval");

  float worst_a = 0, worst_e = 0;
  for (size_t i = 0; i < uv.size(); ++i) {
    Vec3 a, d;
    resp.eval(btf.texel_weights(uv[i]), btf.view_weights(view[i]), a, d);
    const Vec3 e = env.irradiance(normal[i]);
    const Vec3 ga(r[12 * i], r[12 * i + 1], r[12 * i + 2]), gd(r[12 * i + 4], r[12 * i + 5], r[12 * i + 6]),
        ge(r[12 * i + 8], r[12 * i + 9], r[12 * i + 10]);
    const float da = std::max(glm::length(ga - a) / glm::length(a), glm::length(gd - d) / glm::length(d));
    const float de = glm::length(ge - e) / glm::length(e);
    worst_a = std::max(worst_a, da), worst_e = std::max(worst_e, de);
    ASSERT_LE(da, 1e-4f) << "query " << i << " a " << a.x << " gpu " << ga.x << " d " << d.x << " gpu "
                         << gd.x;
    ASSERT_LE(de, 1e-3f) << "query " << i << " n " << normal[i].x << "," << normal[i].y << "," << normal[i].z
                         << " cpu " << e.x << " gpu " << ge.x;
  }
  std::printf(
      "environment lookups, %zu queries: largest relative |cpu - gpu|: response %.2g, irradiance %.2g\n",
      uv.size(), worst_a, worst_e);
}

}  // namespace pelt::gl
#endif
