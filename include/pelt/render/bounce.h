#pragma once
// One bounce of light off the body onto itself (issue 20, multiple scattering at the scale of the
// body). Fur in a crease or in the body's shadow (under the chin, between the paws) is lit in a
// path tracer by the light the lit fur around it sends back; without it pelt has only the
// environment there, and those pixels fall far below the reference (docs/fidelity.md).
//
// Per mesh vertex p, the gathered radiance
//
//   b(p) = (1/π) Σ_q B_q · A_q · cos θ_p · cos θ_q / (r² + A_q / π),
//   B_q  = ρ · (Σ_lights colour · max(0, n_q · l) · visibility + environment irradiance(n_q)),
//
// over emitter vertices q (area A_q, a third of the triangles around it; visibility the body's
// shadow maps, without the fur's opacity maps of render/fur_shadow.h), r = |q − p|, θ the
// angles between each normal and the line between them, both facing each other. B_q is the
// radiance the body leaves q with in the shaders' units (a light of colour 1 lights a white
// Lambertian surface to cos θ; Environment::irradiance is a radiance), so b(p) is in the units of
// Environment::irradiance: the cosine-weighted mean radiance arriving at p from the rest of the
// body, which the shaders add as they add the environment (LambertShader: albedo · b; BtfShader:
// A · b / π with A the BTF's environment response). The denominator is the on-axis irradiance of a
// disk of area A_q, so neighbours do not blow up. ρ is one albedo for the whole body (the BTF's
// response to uniform light seen along the normal, or the Lambertian albedo).
//
// The reading taken where the method is loose: visibility between p and q is not tested (as in
// reflective shadow maps, Dachsbacher & Stamminger 2005; Bunnell's disk form factors, GPU Gems 2,
// ch. 14, gather the same way). On a convex body no two points face each other, so b is 0 there
// and the bounce only lights what is concave; a surface hidden behind another one still counts,
// which overestimates deep folds. One bounce only; between objects of a scene as well.

#include <pelt/core/math.h>
#include <pelt/render/environment.h>
#include <pelt/render/lights.h>

#include <vector>

namespace pelt {

// The scene file's "bounce" section (docs/scene.md).
struct BounceDesc {
  bool enabled = true;  // false: no bounce (the picture before it, bit for bit)
  int emitters = 4096;  // at most this many emitter vertices (an even stride through the mesh)
};

// b(p) at every vertex of the mesh (positions, unit normals, triangles), from the lights (their
// shadow maps, where they have one, give the visibility) and the environment (may be null).
std::vector<Vec3> bounce_radiance(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                                  const std::vector<glm::uvec3>& triangles, const std::vector<Light>& lights,
                                  const Environment* environment, const Vec3& albedo, int max_emitters);

}  // namespace pelt
