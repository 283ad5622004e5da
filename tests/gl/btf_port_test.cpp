// The GLSL port of the BTF lookup (shading.glsl) against LowPassBtf on the CPU.
#include "port_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/btf/btf.h>

namespace pelt::gl {
namespace {

using port::random_dir;

// Evaluates the BTF at the queries on the GPU.
std::vector<Vec3> gpu_eval(const LowPassBtf& btf, const std::vector<Vec2>& uv, const std::vector<Vec3>& view,
                           const std::vector<Vec3>& light) {
  std::string text;
  Program p = port::lookup_program("btf eval", "light", 7, 8,
                                   "  results[i] = vec4(btf_eval(q.uv_pad.xy, view_weights(q.view.xyz), "
                                   "light_weights(q.light.xyz)), 0.0);\n",
                                   &text);
  const BtfTables tables = btf_tables(btf);
  Buffer bt = make_buffer(), bh = make_buffer(), bq = make_buffer(), br = make_buffer();
  buffer_data(bt, btf.data());
  buffer_data(bh, tables.words);
  buffer_data(bq, port::pack_queries(uv, view, light));
  buffer_data(br, uv.size() * 16, nullptr);
  p.use();
  glUniform1ui(p.uniform("u_n"), GLuint(uv.size()));
  set_btf_uniforms(p, btf, tables, 1.0f);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, bt.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, bh.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, bq.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, br.id());
  const std::vector<float> r = port::dispatch_and_read(br, uv.size(), uv.size() * 4, "btf eval");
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
