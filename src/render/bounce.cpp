#include <pelt/render/bounce.h>

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/render/shaders.h>

namespace pelt {
namespace {

struct Emitter {
  Vec3 p, n, power;  // power: B_q · A_q
  float area_over_pi;
};

}  // namespace

std::vector<Vec3> bounce_radiance(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                  const std::vector<glm::uvec3>& triangles, const std::vector<Light>& lights,
                                  const Environment* environment, const Vec3& albedo, int max_emitters) {
  const size_t V = positions.size();
  PELT_CHECK(normals.size() == V) << normals.size() << " normals for " << V << " vertices";
  PELT_CHECK(max_emitters > 0) << "max_emitters " << max_emitters;
  std::vector<float> area(V, 0.0f);
  for (const glm::uvec3& t : triangles) {
    const float a =
        glm::length(glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x])) / 6.0f;
    area[t.x] += a, area[t.y] += a, area[t.z] += a;
  }
  // An even stride through the vertices, their areas scaled so the emitters cover the whole body.
  const size_t stride = std::max<size_t>(1, (V + size_t(max_emitters) - 1) / size_t(max_emitters));
  double total = 0, chosen = 0;
  for (size_t i = 0; i < V; ++i) total += area[i], chosen += i % stride == 0 ? area[i] : 0.0f;
  const float scale = chosen > 0 ? float(total / chosen) : 0.0f;
  // B_q: a Lambertian surface of the body's albedo under the lights (with the body's shadows) and
  // the environment, as the bare body is shaded (no ambient: only the scene's own light bounces).
  // The fur's opacity maps are left out: they follow the points and the micropolygon size, which
  // the bounce then would too, for a second-order change (fur shadowing the fur that bounces).
  LambertShader lit(lights, 1.0f, 0.0f, environment);
  lit.set_fur_shadows(false);
  std::vector<Emitter> em;
  em.reserve(V / stride + 1);
  for (size_t q = 0; q < V; q += stride) {
    const float a = area[q] * scale;
    if (!(a > 0)) continue;
    ShadePoint sp;
    sp.p = positions[q], sp.n = normals[q];
    const Vec3 b = albedo * lit.shade(sp, normals[q]);
    if (b.x <= 0 && b.y <= 0 && b.z <= 0) continue;
    em.push_back({positions[q], normals[q], b * a, a / kPi});
  }
  std::vector<Vec3> out(V, Vec3(0));
  if (em.empty()) return out;
  parallel_for(V, 256, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3 p = positions[i], n = normals[i];
      Vec3 sum(0);
      for (const Emitter& q : em) {
        const Vec3 d = q.p - p;
        const float r2 = glm::dot(d, d);
        const float cp = glm::dot(n, d), cq = -glm::dot(q.n, d);  // both times r
        if (!(cp > 0 && cq > 0) || !(r2 > 1e-20f)) continue;
        sum += q.power * (cp * cq / (r2 * (r2 + q.area_over_pi)));
      }
      out[i] = sum * (1.0f / kPi);
    }
  });
  return out;
}

}  // namespace pelt
