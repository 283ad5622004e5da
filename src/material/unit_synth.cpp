#include <pelt/material/unit_synth.h>

#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/core/text.h>
#include <pelt/material/view_select.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pelt {

namespace {

// A view of the unit: θ between the tilt axis and the eye, φ about it (radians).
struct Dir {
  float theta, phi;
};

// Throws UsageError for options out of range; messages name the command-line option each
// setting comes from.
void check_options(const UnitSynthOptions& opt) {
  if (opt.thetas_deg.empty()) throw UsageError("--angles: no view angles given");
  if (opt.size < 8 || opt.size > 4096)
    throw UsageError("--size: expected a height in [8, 4096] pixels, got " + std::to_string(opt.size));
  for (float t : opt.thetas_deg)
    if (!(t >= 0.0f && t <= 180.0f))
      throw UsageError("--angles: expected view angles in [0, 180] degrees, got " + compact_number(t));
  for (float p : opt.phis_deg)
    if (!(p >= 0.0f && p <= 360.0f))
      throw UsageError("--phi: expected azimuths in [0, 360] degrees, got " + compact_number(p));
}

// The views, in the order given (θ major), poles once; throws UsageError for a view given twice.
std::vector<Dir> unit_views(const UnitSynthOptions& opt, UnitKind kind) {
  std::vector<Dir> dirs;
  for (float t : opt.thetas_deg) {
    if (kind == UnitKind::Isotropic) {
      dirs.push_back({radians(t), radians(90.0f)});
      continue;
    }
    for (float p : opt.phis_deg) {
      dirs.push_back({radians(t), radians(p)});
      if (t == 0.0f || t == 180.0f) break;
    }
  }
  for (size_t i = 0; i < dirs.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const bool same = kind == UnitKind::Isotropic
                            ? dirs[i].theta == dirs[j].theta
                            : glm::length(unit_direction(dirs[i].theta, dirs[i].phi) -
                                          unit_direction(dirs[j].theta, dirs[j].phi)) < 1e-5f;
      if (!same) continue;
      if (kind == UnitKind::Isotropic)
        throw UsageError("--angles: " + compact_number(degrees(dirs[i].theta)) + " is given twice");
      throw UsageError("--angles, --phi: theta " + compact_number(degrees(dirs[i].theta)) + ", phi " +
                       compact_number(degrees(dirs[i].phi)) + " is the same view as theta " +
                       compact_number(degrees(dirs[j].theta)) + ", phi " +
                       compact_number(degrees(dirs[j].phi)));
    }
  return dirs;
}

// One scale for all views: the tallest and widest projection of the tuft over all of them.
struct UnitFraming {
  std::vector<ImageAxes> axes;
  std::vector<float> mid;  // per view: the centre of the tuft's projection on the up axis
  float height = 0.0f;     // world height of every image
  int w_px = 0, h_px = 0;
};

UnitFraming frame_views(const StrandPatch& tuft, const std::vector<Dir>& dirs, int size) {
  float maxr = 0.0f;
  for (const Strand& s : tuft.strands)
    for (float r : s.radius) maxr = std::max(maxr, r);
  UnitFraming fr;
  float half_width = 0.0f;
  for (const Dir& d : dirs) {
    const ImageAxes a = unit_image_axes(d.theta, d.phi);
    float lo = 1e30f, hi = -1e30f;
    for (const Strand& s : tuft.strands) {
      for (const Vec3& p : s.points) {
        const float y = glm::dot(p, a.up), x = glm::dot(p, a.right);
        lo = std::min(lo, y), hi = std::max(hi, y);
        half_width = std::max(half_width, std::abs(x));
      }
    }
    fr.axes.push_back(a);
    fr.mid.push_back(0.5f * (lo + hi));
    fr.height = std::max(fr.height, hi - lo);
  }
  // A margin of about 4% and two pixels, so no fibre touches the image's edge.
  fr.height = (fr.height + 2.0f * maxr) * (1.04f + 4.0f / float(size));
  half_width = (half_width + maxr) * (1.04f + 4.0f / float(size));
  fr.h_px = size;
  fr.w_px = std::max(8, 2 * int(std::ceil(float(fr.h_px) * half_width / fr.height)));
  return fr;
}

// Scales the gray of every view once for the whole unit so that its mean over the covered
// pixels is 0.6 (clamped to 1).
void normalise_gray(MaterialUnit& unit) {
  // The alpha-weighted mean of the gray scaled by k and clipped at 1 (a bright highlight saturates).
  auto mean_at = [&](float k) {
    double sum = 0.0, wsum = 0.0;
    for (const UnitView& v : unit.views)
      for (size_t p = 0; p < v.image.pixel_count(); ++p) {
        sum += double(std::min(1.0f, v.image.data()[2 * p] * k)) * v.image.data()[2 * p + 1];
        wsum += v.image.data()[2 * p + 1];
      }
    return wsum > 0.0 ? sum / wsum : 0.0;
  };
  const double m1 = mean_at(1.0f);
  if (!(m1 > 0.0)) return;
  // The scale whose clipped mean is 0.6: from the unclipped one, raised while clipping costs more
  // than 1e-4 (the clipped mean grows with k, so this converges from below).
  float k = float(0.6 / m1);
  for (int i = 0; i < 16; ++i) {
    const double m = mean_at(k);
    if (!(m > 0.0) || std::abs(m - 0.6) < 1e-4) break;
    k *= float(0.6 / m);
  }
  for (UnitView& v : unit.views)
    for (size_t p = 0; p < v.image.pixel_count(); ++p)
      v.image.data()[2 * p] = std::min(1.0f, v.image.data()[2 * p] * k);
}

}  // namespace

float default_fill(FibreModel fibre) {
  return fibre == FibreModel::Chiang ? 0.03f : 0.25f;
}

MaterialUnit synth_unit(const UnitSynthOptions& opt) {
  check_options(opt);
  MaterialUnit unit;
  unit.name = opt.name.empty() ? std::string(strand_preset_name(opt.preset)) : opt.name;
  unit.kind = opt.phis_deg.empty() ? UnitKind::Isotropic : UnitKind::Anisotropic;
  const std::vector<Dir> dirs = unit_views(opt, unit.kind);
  const StrandPatch tuft = make_tuft(opt.preset, opt.seed);
  const UnitFraming fr = frame_views(tuft, dirs, opt.size);

  StrandRenderOptions ro;
  ro.supersampling = std::clamp(opt.supersampling, 1, 8);
  ro.ambient = opt.fill >= 0.0f ? opt.fill : default_fill(opt.fibre);
  ro.shadow_resolution = 128;
  ro.shadow_layers = 48;
  ro.fibre = opt.fibre;
  const Vec3 key = glm::normalize(Vec3(0.75f, 0.25f, 0.6f));  // from the normal side, towards the tips
  Progress progress(std::string("unit synth ").append(unit.name), dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    StrandCamera cam;
    cam.framing = StrandCamera::Framing::Ortho;
    cam.view = fr.axes[i].toward_eye;
    cam.up = fr.axes[i].up;
    cam.center = fr.axes[i].up * fr.mid[i];
    cam.extent = fr.height;
    cam.width = fr.w_px, cam.height = fr.h_px;
    const std::vector<StrandLight> lights{{key, Vec3(0.8f)}, {fr.axes[i].toward_eye, Vec3(0.45f)}};
    const StrandImage img = render_strands(tuft, cam, lights, ro);
    UnitView v;
    v.theta = dirs[i].theta;
    v.phi = unit.kind == UnitKind::Isotropic ? 0.0f : dirs[i].phi;
    v.image = img.rgba.converted(2);
    v.root = Vec2(0.5f, std::clamp(0.5f - fr.mid[i] / fr.height, 0.0f, 1.0f));
    v.aspect = float(fr.w_px) / float(fr.h_px);
    unit.views.push_back(std::move(v));
    progress.advance();
  }
  progress.finish();
  normalise_gray(unit);
  std::ostringstream os;
  os << "synthetic " << strand_preset_name(opt.preset) << " (pelt unit synth --preset "
     << strand_preset_name(opt.preset) << " --seed " << opt.seed;
  if (opt.fibre != UnitSynthOptions{}.fibre) os << " --fibre " << fibre_model_name(opt.fibre);
  if (opt.fill >= 0.0f && opt.fill != default_fill(opt.fibre)) os << " --fill " << opt.fill;
  os << ")";
  unit.description = os.str();
  unit.finalize("unit synth");
  return unit;
}

}  // namespace pelt
