// The GLSL port of the environment lookups (shading.glsl: env_irradiance, env_response) against
// Environment::irradiance and BtfEnvResponse::eval on the CPU. The response is the same sums
// (relative 1e-4); the irradiance goes through atan and acos, which llvmpipe rounds a little
// differently (relative 1e-3).
#include "port_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/btf/env_response.h>
#include <pelt/render/environment.h>

#include <cstdio>

namespace pelt::gl {
namespace {

using port::random_dir;

// The response (a, d) and the irradiance at q.n, as three vec4s a query.
const char* kEnvBody = R"(  vec3 a, d;
  env_response(q.uv_pad.xy, view_weights(q.view.xyz), a, d);
  results[3u * i] = vec4(a, 0.0);
  results[3u * i + 1u] = vec4(d, 0.0);
  results[3u * i + 2u] = vec4(env_irradiance(q.n.xyz), 0.0);
)";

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

  std::string text;
  Program p = port::lookup_program("env eval", "n", 2, 3, kEnvBody, &text);
  const BtfTables tables = btf_tables(btf);
  Buffer bh = make_buffer(), br = make_buffer(), bq = make_buffer(), bo = make_buffer();
  buffer_data(bh, tables.words);
  buffer_data(br, resp.data());
  buffer_data(bq, port::pack_queries(uv, view, normal));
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
  const std::vector<float> r = port::dispatch_and_read(bo, uv.size(), uv.size() * 12, "env eval");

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
