#include <pelt/render/micropolygons.h>

#include <pelt/core/parallel.h>

#include <algorithm>
#include <cmath>

namespace pelt {

namespace {
// A unit vector perpendicular to v, from `hint` when it is not parallel to v.
Vec3 perpendicular(const Vec3& v, const Vec3& hint) {
  const Vec3 p = hint - glm::dot(hint, v) * v;
  if (glm::dot(p, p) > 1e-8f) return glm::normalize(p);
  Vec3 t, b;
  orthonormal_basis(v, t, b);
  return t;
}
}  // namespace

MicropolygonFrame micropolygon_frame(const Vec3& n, const Vec3& t, const Vec3& v, float L, float W,
                                     float switch_rad, float blend_rad, const Vec3& cam_right) {
  MicropolygonFrame f;
  const float cos_a = std::clamp(glm::dot(t, v), -1.0f, 1.0f);
  const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
  const float sin_switch = std::sin(switch_rad),
              sin_full = std::sin(std::min(switch_rad + blend_rad, kPi / 2));
  // Weight of the first rule: 0 below the switch angle, 1 above switch + blend, smooth between.
  float w1 = 1;
  if (sin_a <= sin_switch) {
    w1 = 0;
  } else if (sin_a < sin_full) {
    const float s = (std::asin(sin_a) - switch_rad) / std::max(blend_rad, 1e-6f);
    w1 = s * s * (3 - 2 * s);
  }
  f.rule1_weight = w1;
  Vec3 pv1(0), pv2(0);
  if (w1 > 0) pv1 = t * (L / sin_a);
  if (w1 < 1) {
    // Second rule: ph = N(n × v); pv = N(v × ph) is n's apparent direction.
    const Vec3 nv = glm::cross(n, v);
    const Vec3 ph2 =
        glm::dot(nv, nv) > 1e-10f ? glm::normalize(nv) : perpendicular(v, cam_right);  // n ∥ v too
    pv2 = L * glm::cross(v, ph2);
  }
  Vec3 pv = w1 * pv1 + (1 - w1) * pv2;
  // Keep the apparent height L through the blend.
  const Vec3 apparent = pv - glm::dot(pv, v) * v;
  const float alen = glm::length(apparent);
  if (alen < 1e-6f * L) {
    // The blended edges cancelled (rare): the second rule's edge alone.
    pv = w1 < 1 ? pv2 : L * glm::cross(v, perpendicular(v, cam_right));
  } else if (w1 < 1) {
    pv *= L / alen;
  }
  const Vec3 pvv = glm::cross(pv, v);
  const Vec3 ph = glm::dot(pvv, pvv) > 1e-12f * L * L ? glm::normalize(pvv) : perpendicular(v, cam_right);
  f.pv = pv;
  f.ph = ph * W;
  return f;
}

void build_micropolygons(const Vec3* positions, const Vec3* normals, const Vec3* tilts, size_t count,
                         const Camera& cam, const MicropolygonParams& prm, const ViewSelector& selector,
                         std::vector<Micropolygon>& out, const float* scales) {
  // Two parallel passes over the same fixed chunks: the first marks the kept (front-facing)
  // points and counts them per chunk, the second builds each chunk's micropolygons straight into
  // their final slots (chunk offset = the kept counts of the chunks before it), so the output order
  // is the point order with no serial compaction. The second pass reads the marks rather than
  // repeating the test, so both passes agree whatever the compiler does with the arithmetic.
  constexpr size_t kGrain = 4096;
  const size_t chunks = (count + kGrain - 1) / kGrain;
  // Reused between calls (every entry below `count` is written before it is read). Thread-local
  // for concurrent callers; the lambdas below use the pointer, not the name, which on a worker
  // thread would be that thread's own buffer.
  thread_local std::vector<uint8_t> keep_buffer;
  if (keep_buffer.size() < count) keep_buffer.resize(count);
  uint8_t* const keep = keep_buffer.data();
  std::vector<size_t> offset(chunks + 1, 0);
  parallel_for(count, kGrain, [&](size_t b, size_t e) {
    size_t kept = 0;
    for (size_t i = b; i < e; ++i) {
      const bool k =
          !(prm.cull_backfacing && glm::dot(normals[i], cam.view_vector(positions[i])) < prm.cull_min_cos);
      keep[i] = k;
      kept += k;
    }
    offset[b / kGrain + 1] = kept;
  });
  for (size_t c = 0; c < chunks; ++c) offset[c + 1] += offset[c];
  out.resize(offset[chunks]);
  const float img_h = float(std::max(1, prm.image_height)), img_w = float(std::max(1, prm.image_width));
  const Camera::PixelSize pixel_size = cam.pixel_size();
  parallel_for(count, kGrain, [&](size_t b, size_t e) {
    size_t w = offset[b / kGrain];
    for (size_t i = b; i < e; ++i) {
      if (!keep[i]) continue;
      const Vec3 p = positions[i], n = normals[i], t = tilts[i];
      const Vec3 v = cam.view_vector(p);
      const float s = scales ? scales[i] : 1.0f, height = prm.height * s;
      const MicropolygonFrame f =
          micropolygon_frame(n, t, v, height, prm.width * s, prm.switch_rad, prm.blend_rad, cam.right);
      Micropolygon& m = out[w++];
      m.images = selector.select(n, t, v);
      // Centre anchor: the quad's centre on the point (the paper); base: the root on the point,
      // the root of the view drawn (of the heaviest, when views are blended): each view of a unit
      // frames its tuft differently (0.05 from the side, 0.4 seen along the strands).
      const size_t img = m.images.image[0];
      const float v0 = prm.anchor == Anchor::Center   ? -0.5f
                       : img < prm.view_root_v.size() ? -prm.view_root_v[img]
                                                      : 0.0f;
      const Vec3 base = p + v0 * f.pv - 0.5f * f.ph;
      m.corner[0] = base;
      m.corner[1] = base + f.ph;
      m.corner[2] = base + f.ph + f.pv;
      m.corner[3] = base + f.pv;
      m.point = p;
      m.id = uint32_t(i);
      m.second_rule = f.rule1_weight < 1;
      const float depth = cam.orthographic() ? 1.0f : std::max(1e-6f, glm::dot(p - cam.eye, cam.forward));
      const float px = pixel_size.at(depth);
      const float h_px = height / px, w_px = glm::length(f.ph) / px;
      const float footprint = std::max(
          0.0f, std::max(std::log2(img_h / std::max(h_px, 1e-3f)), std::log2(img_w / std::max(w_px, 1e-3f))));
      m.lod = micropolygon_lod(footprint, prm.strand_texels, prm.max_sharpen);
    }
  });
}

}  // namespace pelt
