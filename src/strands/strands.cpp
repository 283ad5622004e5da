// The procedural strand model of strands.h: fur locks, carpet tufts, towel loops, and tileable
// patches of them.
#include <pelt/strands/strands.h>

#include <pelt/core/error.h>
#include <pelt/core/rng.h>

#include <algorithm>
#include <cmath>

namespace pelt {

const char* strand_preset_name(StrandPreset preset) {
  switch (preset) {
    case StrandPreset::Fur:
      return "fur";
    case StrandPreset::Carpet:
      return "carpet";
    case StrandPreset::Towel:
      return "towel";
  }
  return "?";
}

StrandPreset parse_strand_preset(const std::string& name) {
  if (name == "fur") return StrandPreset::Fur;
  if (name == "carpet") return StrandPreset::Carpet;
  if (name == "towel") return StrandPreset::Towel;
  throw UsageError("unknown preset '" + name + "' (choose fur, carpet or towel)");
}

size_t StrandPatch::point_count() const {
  size_t n = 0;
  for (const Strand& s : strands) n += s.points.size();
  return n;
}

namespace {

constexpr float kTwoPi = 2.0f * kPi;

// Rodrigues' rotation of v about the unit axis by `angle`.
Vec3 rotate(const Vec3& v, const Vec3& axis, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0f - c);
}

Vec2 disc(Rng& rng) {
  const float r = std::sqrt(rng.uniform()), a = kTwoPi * rng.uniform();
  return {r * std::cos(a), r * std::sin(a)};
}

// Roughly normal, mean 0, standard deviation 1 (sum of three uniforms).
float gauss(Rng& rng) {
  return (rng.uniform() + rng.uniform() + rng.uniform() - 1.5f) * 2.0f;
}

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

Vec3 vary(Rng& rng, const Vec3& base, float amount) {
  const float k = std::exp(amount * gauss(rng));
  const Vec3 tint(1.0f + 0.3f * amount * gauss(rng), 1.0f, 1.0f + 0.3f * amount * gauss(rng));
  return glm::clamp(base * k * tint, Vec3(0.01f), Vec3(0.95f));
}

// Turns the strands about the root so that the root-to-mean-tip line is +z.
void align_to_z(std::vector<Strand>& strands) {
  Vec3 tip(0.0f);
  for (const Strand& s : strands) tip += s.points.back();
  const Vec3 axis = normalize_or(tip, Vec3(0, 0, 1));
  const Vec3 z(0, 0, 1);
  const Vec3 c = glm::cross(axis, z);
  const float sn = glm::length(c);
  if (sn < 1e-7f) return;
  const float angle = std::atan2(sn, glm::dot(axis, z));
  const Vec3 k = c / sn;
  for (Strand& s : strands)
    for (Vec3& p : s.points) p = rotate(p, k, angle);
}

// ---- fur: a lock of curved, tapered hairs ----
struct FurParams {
  int count = 48;
  float spread = 0.05f;  // radius of the root disc
  float bend = 0.45f;    // curvature towards −x (the skin side), radians per unit length
};

void make_fur(Rng& rng, const FurParams& fp, std::vector<Strand>& out) {
  const Vec3 base_albedo(0.50f, 0.38f, 0.27f);
  const int n = 16;
  for (int i = 0; i < fp.count; ++i) {
    const bool guard = rng.uniform() < 0.12f;  // longer, thicker guard hairs over the underfur
    const Vec2 root = disc(rng) * fp.spread;
    const float length = guard ? 1.0f + 0.15f * rng.uniform() : 0.68f + 0.32f * rng.uniform();
    const float r0 = guard ? 0.0105f : 0.0080f * (0.85f + 0.3f * rng.uniform()), r1 = 0.0015f;
    const Vec2 q = disc(rng);
    Vec3 dir = glm::normalize(Vec3(0, 0, 1) + Vec3(root / fp.spread * 0.18f + q * 0.10f, 0.0f));
    const float bend = fp.bend * (0.7f + 0.6f * rng.uniform());
    const Vec3 bend_dir = glm::normalize(Vec3(-1.0f, 0.35f * gauss(rng), 0.0f));
    const float wave_amp = 0.006f * rng.uniform(), wave_freq = 2.0f + 2.0f * rng.uniform(),
                wave_phase = kTwoPi * rng.uniform();
    Strand s;
    s.albedo = vary(rng, guard ? base_albedo * 0.7f : base_albedo, 0.18f);
    Vec3 p(root, 0.0f);
    const float ds = length / float(n - 1);
    for (int k = 0; k < n; ++k) {
      const float t = float(k) / float(n - 1);
      Vec3 side = glm::cross(dir, Vec3(0, 1, 0));
      side = normalize_or(side, Vec3(1, 0, 0));
      s.points.push_back(p + side * (wave_amp * std::sin(wave_phase + kTwoPi * wave_freq * t) * t));
      s.radius.push_back(r1 + (r0 - r1) * (1.0f - smoothstep(0.35f, 1.0f, t)));
      const Vec3 axis = glm::cross(dir, bend_dir);
      const float al = glm::length(axis);
      if (al > 1e-6f) dir = glm::normalize(rotate(dir, axis / al, bend * ds));
      p += dir * ds;
    }
    out.push_back(std::move(s));
  }
}

// ---- carpet: a dense, upright, twisted cut-pile tuft of two plies ----
struct CarpetParams {
  int per_ply = 26;
  float height = 1.0f;
};

void make_carpet(Rng& rng, const CarpetParams& cp, std::vector<Strand>& out) {
  const Vec3 base_albedo(0.46f, 0.15f, 0.11f);
  const int n = 22;
  const float ply_radius = 0.042f, fibre_spread = 0.036f, twist = 1.1f;
  const Vec2 lean = disc(rng) * 0.05f;
  for (int ply = 0; ply < 2; ++ply) {
    const float phase = kPi * float(ply) + 0.3f * gauss(rng);
    for (int i = 0; i < cp.per_ply; ++i) {
      const Vec2 off = disc(rng);
      const float rho = fibre_spread * glm::length(off), beta = std::atan2(off.y, off.x);
      const float h = cp.height * (0.95f + 0.08f * rng.uniform());
      const float bloom = 0.5f + 0.6f * rng.uniform();
      Strand s;
      s.albedo = vary(rng, base_albedo, 0.10f);
      for (int k = 0; k < n; ++k) {
        const float t = float(k) / float(n - 1);
        const float psi = phase + kTwoPi * twist * t;
        const float b = beta - kTwoPi * 1.4f * t;  // fibres turn the other way inside the ply
        Vec2 xy = ply_radius * Vec2(std::cos(psi), std::sin(psi)) + rho * Vec2(std::cos(b), std::sin(b));
        const float open = smoothstep(0.72f, 1.0f, t);  // the cut ends splay open
        xy *= 1.0f + bloom * open * open;
        xy += lean * t;
        s.points.push_back(Vec3(xy, h * t));
        s.radius.push_back(0.0068f - 0.0012f * t);
      }
      out.push_back(std::move(s));
    }
  }
}

// ---- towel: a loop of two-ply yarn (terry pile) ----
struct TowelParams {
  int per_ply = 13;
  float height = 0.72f;
  float half_width = 0.15f;
};

void make_towel(Rng& rng, const TowelParams& tp, std::vector<Strand>& out) {
  const Vec3 base_albedo(0.78f, 0.76f, 0.70f);
  const int n = 44;
  const float h = tp.height * (0.92f + 0.16f * rng.uniform()), w = tp.half_width, bulge = 0.08f;
  const float out_of_plane = 0.05f * gauss(rng);
  const float ply_radius = 0.022f, fibre_spread = 0.018f, twist = 3.5f;
  auto centre = [&](float u) {
    const float a = kPi * u;
    return Vec3(-std::cos(a) * (w + bulge * std::sin(a)), out_of_plane * std::sin(2.0f * a), h * std::sin(a));
  };
  for (int ply = 0; ply < 2; ++ply) {
    const float phase = kPi * float(ply);
    for (int i = 0; i < tp.per_ply; ++i) {
      const Vec2 off = disc(rng);
      const float rho = fibre_spread * glm::length(off), beta = std::atan2(off.y, off.x);
      const bool stray = rng.uniform() < 0.15f;  // a few loose fibres make the yarn fuzzy
      const float fuzz = stray ? 0.02f : 0.004f;
      const float f1 = kTwoPi * rng.uniform(), f2 = kTwoPi * rng.uniform(), k1 = 3.0f + 4.0f * rng.uniform();
      Strand s;
      s.albedo = vary(rng, base_albedo, 0.06f);
      for (int k = 0; k < n; ++k) {
        const float u = float(k) / float(n - 1);
        const Vec3 c = centre(u);
        const Vec3 tan =
            glm::normalize(centre(std::min(1.0f, u + 1e-3f)) - centre(std::max(0.0f, u - 1e-3f)));
        const Vec3 b0 = glm::normalize(Vec3(0, 1, 0) - glm::dot(Vec3(0, 1, 0), tan) * tan);
        const Vec3 n0 = glm::cross(b0, tan);
        const float psi = phase + kTwoPi * twist * u, bb = beta + kTwoPi * 2.0f * u;
        Vec2 o = ply_radius * Vec2(std::cos(psi), std::sin(psi)) + rho * Vec2(std::cos(bb), std::sin(bb));
        o += fuzz * Vec2(std::sin(f1 + k1 * kTwoPi * u), std::sin(f2 + 0.7f * k1 * kTwoPi * u)) *
             std::sin(kPi * u);
        Vec3 p = c + o.x * n0 + o.y * b0;
        p.z = std::max(p.z, 0.0f);
        s.points.push_back(p);
        s.radius.push_back(0.0055f);
      }
      out.push_back(std::move(s));
    }
  }
}

// One whole tuft of the preset (the unit's; the patch plants the same).
void build_tuft(StrandPreset preset, Rng& rng, std::vector<Strand>& out) {
  switch (preset) {
    case StrandPreset::Fur:
      make_fur(rng, FurParams{}, out);
      break;
    case StrandPreset::Carpet:
      make_carpet(rng, CarpetParams{}, out);
      break;
    case StrandPreset::Towel:
      make_towel(rng, TowelParams{}, out);
      break;
  }
}

// Kajiya–Kay's diffuse, specular and shininess, and the Chiang fibre's roughness: the references'
// Principled Hair roughness per preset (tools/reference/render_reference.py, HAIR_ROUGHNESS).
StrandShading preset_shading(StrandPreset preset) {
  switch (preset) {
    case StrandPreset::Fur:
      return {1.0f, 0.30f, 60.0f, 0.30f};
    case StrandPreset::Carpet:
      return {1.0f, 0.12f, 25.0f, 0.45f};
    case StrandPreset::Towel:
      return {1.0f, 0.05f, 12.0f, 0.60f};
  }
  return {};
}

}  // namespace

StrandPatch make_tuft(StrandPreset preset, uint64_t seed) {
  Rng rng(mix64(seed), 0x7475667473ull + uint64_t(preset));
  StrandPatch patch;
  patch.shading = preset_shading(preset);
  build_tuft(preset, rng, patch.strands);
  if (preset != StrandPreset::Towel) align_to_z(patch.strands);  // a loop is upright by construction
  return patch;
}

PatchStatistics patch_statistics(StrandPreset preset) {
  PatchStatistics st;
  switch (preset) {
    case StrandPreset::Fur:
      st.density = 2.6f, st.elevation = radians(30.0f), st.albedo = Vec3(0.50f, 0.38f, 0.27f);
      st.albedo_variation = 0.18f;
      break;
    case StrandPreset::Carpet:
      st.density = 4.2f, st.elevation = radians(90.0f), st.albedo = Vec3(0.46f, 0.15f, 0.11f);
      st.albedo_variation = 0.10f;
      break;
    case StrandPreset::Towel:
      st.density = 2.9f, st.elevation = radians(70.0f), st.albedo = Vec3(0.78f, 0.76f, 0.70f);
      st.albedo_variation = 0.06f;
      break;
  }
  st.base_albedo = 0.5f * st.albedo;
  return st;
}

float patch_period(StrandPreset preset) {
  const PatchStatistics st = patch_statistics(preset);
  return float(st.tufts_a_side) / st.density;
}

namespace {

// Where one tuft of a patch stands: its root on the base, its turn about z and its scale.
struct TuftPlacement {
  Vec3 root;
  float cos_turn, sin_turn, scale;
};

// Maps a tuft (in its tilt frame) into the patch at `place`, the tilt frame being
// r = (−sin e, 0, cos e), s = (0, −1, 0), t = (cos e, 0, sin e); each strand's root is moved by
// whole periods into the square and onto the base plane, nothing below it.
void place_tuft(std::vector<Strand>& tuft, const TuftPlacement& place, float elevation, float period,
                std::vector<Strand>& out) {
  const float se = std::sin(elevation), ce = std::cos(elevation);
  const Vec3 r(-se, 0.0f, ce), s(0.0f, -1.0f, 0.0f), t(ce, 0.0f, se);
  const float ct = place.cos_turn, st = place.sin_turn;
  for (Strand& strand : tuft) {
    for (Vec3& p : strand.points) {
      const Vec3 q = (p.x * r + p.y * s + p.z * t) * place.scale;
      p = Vec3(ct * q.x - st * q.y, st * q.x + ct * q.y, q.z);
    }
    for (float& rad : strand.radius) rad *= place.scale;
    const Vec3 root = strand.points.front() + place.root;
    const Vec3 shift(place.root.x - period * std::floor(root.x / period),
                     place.root.y - period * std::floor(root.y / period), -root.z);
    for (size_t k = 0; k < strand.points.size(); ++k) {
      Vec3& p = strand.points[k];
      p += shift;
      p.z = std::max(p.z, k == 0 ? 0.0f : strand.radius[k]);
    }
    out.push_back(std::move(strand));
  }
}

}  // namespace

StrandPatch make_patch(StrandPreset preset, uint64_t seed, float tile_size) {
  PELT_CHECK(tile_size > 0.0f && std::isfinite(tile_size)) << tile_size;
  Rng rng(mix64(seed), 0x7061746368ull + uint64_t(preset));
  const PatchStatistics stats = patch_statistics(preset);
  StrandPatch patch;
  patch.shading = preset_shading(preset);
  patch.period = tile_size;
  patch.elevation = stats.elevation;
  const int n = std::max(1, int(std::lround(tile_size * stats.density)));
  PELT_CHECK(size_t(n) * size_t(n) <= 1u << 20) << "patch too large: " << n << " x " << n << " tufts";
  const float cell = tile_size / float(n), v = stats.albedo_variation;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      std::vector<Strand> tuft;
      build_tuft(preset, rng, tuft);
      if (preset != StrandPreset::Towel) align_to_z(tuft);  // a loop is upright by construction
      // As the acquisition's material: the colour times 1 ± v, the same for guard hairs.
      for (Strand& strand : tuft) strand.albedo = stats.albedo * (1.0f - v + 2.0f * v * rng.uniform());
      TuftPlacement place;
      place.root = Vec3((float(i) + 0.5f + 0.7f * (rng.uniform() - 0.5f)) * cell,
                        (float(j) + 0.5f + 0.7f * (rng.uniform() - 0.5f)) * cell, 0.0f);
      const float turn = preset == StrandPreset::Fur ? radians(12.0f) * (2.0f * rng.uniform() - 1.0f)
                                                     : kTwoPi * rng.uniform();
      place.cos_turn = std::cos(turn), place.sin_turn = std::sin(turn);
      place.scale = 0.92f + 0.16f * rng.uniform();
      place_tuft(tuft, place, stats.elevation, tile_size, patch.strands);
    }
  }
  return patch;
}

}  // namespace pelt
