#include <pelt/metrics/compare.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/metrics/plane.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace pelt::metrics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(double x, double y) {
  return std::isfinite(x) && std::isfinite(y) && y != 0 ? x / y : kNaN;
}

bool has_alpha(const Image& im) {
  return im.channels() == 2 || im.channels() == 4;
}

Vec3 rgb_of(const float* p, int channels) {
  return channels >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
}

std::string hex_color(const Vec3& srgb) {
  char buf[8];
  auto code = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", code(srgb.x), code(srgb.y), code(srgb.z));
  return buf;
}

// The most common 8-bit sRGB colour of the border pixels, when at least half of them share it.
bool border_color(const Image& im, Vec3& out) {
  std::map<uint32_t, size_t> counts;
  size_t n = 0;
  auto add = [&](int x, int y) {
    const Vec3 c = rgb_of(im.pixel(x, y), im.channels());
    const uint32_t code = uint32_t(linear_to_srgb8(c.x)) << 16 | uint32_t(linear_to_srgb8(c.y)) << 8 |
                          uint32_t(linear_to_srgb8(c.z));
    ++counts[code], ++n;
  };
  const int w = im.width(), h = im.height();
  for (int x = 0; x < w; ++x) {
    add(x, 0);
    if (h > 1) add(x, h - 1);
  }
  for (int y = 1; y + 1 < h; ++y) {
    add(0, y);
    if (w > 1) add(w - 1, y);
  }
  const auto best = std::max_element(counts.begin(), counts.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  if (best == counts.end() || best->second * 2 < n) return false;
  out = Vec3(float(best->first >> 16 & 255u), float(best->first >> 8 & 255u), float(best->first & 255u)) /
        255.0f;
  return true;
}

void check_finite(const NamedImage& im) {
  const int c = im.image.channels();
  const auto& d = im.image.data();
  for (size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i])) {
      const size_t px = i / size_t(c);
      throw InputError(im.name, "pixel (" + std::to_string(px % size_t(im.image.width())) + ", " +
                                    std::to_string(px / size_t(im.image.width())) +
                                    ") holds a value that is not a finite number");
    }
  }
}

void check_same_size(const NamedImage& ref, const NamedImage& other) {
  if (other.image.width() != ref.image.width() || other.image.height() != ref.image.height()) {
    throw InputError(other.name, "is " + std::to_string(other.image.width()) + " x " +
                                     std::to_string(other.image.height()) + " pixels but " + ref.name +
                                     " is " + std::to_string(ref.image.width()) + " x " +
                                     std::to_string(ref.image.height()) +
                                     ": the images must be the same size");
  }
}

void check_options(const CompareOptions& o) {
  if (o.scale_px < 2)
    throw UsageError("the fur scale must be at least 2 pixels (its high-pass needs a window)");
  if (o.coarse_px < 1) throw UsageError("the coarse scale must be at least 1 pixel");
  if (o.band_px < 0) throw UsageError("the band width must not be negative");
  if (o.dark_radius_px < 0) throw UsageError("the dark radius must not be negative");
  if (!(o.covered_threshold > 0 && o.covered_threshold <= 1))
    throw UsageError("the coverage threshold must be in (0, 1]");
  if (!(o.black_threshold >= 0)) throw UsageError("the black threshold must not be negative");
}

// One image made ready: straight linear luminance, coverage, covered mask, premultiplied luminance.
struct Prepared {
  Plane lum, cov, covered, premul;
  size_t covered_px = 0;
  std::string key;
};

Prepared prepare(const NamedImage& im, const CompareOptions& o) {
  check_finite(im);
  Prepared p;
  const int w = im.image.width(), h = im.image.height(), c = im.image.channels();
  const Image cov = coverage_of(im.image, o.key, &p.key);
  p.lum = Plane(w, h), p.cov = Plane(w, h), p.covered = Plane(w, h), p.premul = Plane(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* px = im.image.pixel(x, y);
      const float l = std::max(0.0f, c >= 3 ? gray_from_rgb(px[0], px[1], px[2]) : px[0]);
      const float a = cov.at(x, y, 0);
      p.lum.at(x, y) = l;
      p.cov.at(x, y) = a;
      p.premul.at(x, y) = a * l;
      if (a >= o.covered_threshold) p.covered.at(x, y) = 1.0f, ++p.covered_px;
    }
  return p;
}

// sRGB-encoded, clamped: the value as displayed.
Plane display(const Plane& premul) {
  Plane d(premul.width, premul.height);
  for (size_t i = 0; i < d.size(); ++i) d.v[i] = linear_to_srgb(std::clamp(premul.v[i], 0.0f, 1.0f));
  return d;
}

// Mean SSIM of the display luminance after downsampling by `factor`, over the pixels (at that
// scale) either image covers; over the whole image when neither covers any.
double ssim_at(const Prepared& a, const Prepared& b, int factor, double threshold) {
  const Plane ca = downsample(a.cov, factor), cb = downsample(b.cov, factor);
  const Plane map = ssim_map(display(downsample(a.premul, factor)), display(downsample(b.premul, factor)));
  double sum = 0, all = 0;
  size_t n = 0;
  for (size_t i = 0; i < map.size(); ++i) {
    all += map.v[i];
    if (ca.v[i] >= threshold || cb.v[i] >= threshold) sum += map.v[i], ++n;
  }
  return n ? sum / double(n) : all / double(map.size());
}

double quantile_sorted(const std::vector<float>& s, double q) {
  if (s.empty()) return kNaN;
  const double pos = q * double(s.size() - 1);
  const size_t i = size_t(pos);
  const double f = pos - double(i);
  return i + 1 < s.size() ? s[i] * (1 - f) + s[i + 1] * f : s[i];
}

std::vector<float> covered_values(const Prepared& p) {
  std::vector<float> v;
  v.reserve(p.covered_px);
  for (size_t i = 0; i < p.lum.size(); ++i)
    if (p.covered.v[i] > 0) v.push_back(p.lum.v[i]);
  std::sort(v.begin(), v.end());
  return v;
}

// The high-passed premultiplied luminance P - box(P) (window 2r + 1).
Plane high_pass(const Prepared& p, int r) {
  const Plane low = box_filter(p.premul, r);
  Plane hp(p.premul.width, p.premul.height);
  for (size_t i = 0; i < hp.size(); ++i) hp.v[i] = p.premul.v[i] - low.v[i];
  return hp;
}

// Scharr's derivative of `hp` (y up) per pixel whose 3 x 3 neighbourhood is interior; `used`
// marks those pixels.
struct Gradients {
  Plane gx, gy, used;
};
Gradients gradients_of(const Plane& hp, const Plane& interior) {
  const int w = hp.width, h = hp.height;
  Gradients g{Plane(w, h), Plane(w, h), Plane(w, h)};
  auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && interior.at(x, y) > 0; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = inside(x + dx, y + dy);
      if (!all) continue;
      // Scharr's derivative (smoothing 3 10 3 across the central difference) keeps the measured
      // direction of a fine pattern close to the true one at every angle.
      auto H = [&](int dx, int dy) { return double(hp.at(x + dx, y + dy)); };
      g.gx.at(x, y) =
          float((3 * (H(1, -1) - H(-1, -1)) + 10 * (H(1, 0) - H(-1, 0)) + 3 * (H(1, 1) - H(-1, 1))) / 32);
      g.gy.at(x, y) =
          float(-(3 * (H(-1, 1) - H(-1, -1)) + 10 * (H(0, 1) - H(0, -1)) + 3 * (H(1, 1) - H(1, -1))) / 32);
      g.used.at(x, y) = 1;
    }
  return g;
}

// A structure tensor per pixel from two gradient fields, the products of one's with the other's
// (symmetrised), and its entries summed over the used pixels. From one field twice: the ordinary
// tensor. From two renders of one picture that differ only in their path-tracing noise: the cross
// products, whose expectation is the tensor of the picture without noise (the two noises are
// independent, zero-mean, and independent of the picture).
struct Tensor {
  Plane xx, xy, yy;
  const Plane* used = nullptr;
  double sxx = 0, sxy = 0, syy = 0;
};
Tensor tensor_of(const Gradients& g1, const Gradients& g2) {
  const int w = g1.gx.width, h = g1.gx.height;
  Tensor t{Plane(w, h), Plane(w, h), Plane(w, h), &g1.used};
  for (size_t i = 0; i < g1.used.size(); ++i) {
    if (g1.used.v[i] == 0) continue;
    const double x1 = g1.gx.v[i], y1 = g1.gy.v[i], x2 = g2.gx.v[i], y2 = g2.gy.v[i];
    const double xx = x1 * x2, yy = y1 * y2, xy = 0.5 * (x1 * y2 + y1 * x2);
    t.xx.v[i] = float(xx), t.xy.v[i] = float(xy), t.yy.v[i] = float(yy);
    t.sxx += xx, t.sxy += xy, t.syy += yy;
  }
  return t;
}

// A tensor's anisotropy vector (a - c, 2b): its length over the trace is the coherence.
struct Anisotropy {
  double u = 0, v = 0;
  double dot(const Anisotropy& o) const { return u * o.u + v * o.v; }
};

// Coherence, orientation and local coherence (per scale window, weighted by the window's energy).
// Without a twin, `energy` is the picture's tensor and `own1`, `own2` are null: a window's
// coherence is |anisotropy| / trace. With a twin, `energy` is the cross tensor of the picture and
// its twin (the energy without the noise, in expectation), and the squared anisotropy without the
// noise is estimated as the dot product of the anisotropies of the picture's own tensor and of the
// twin's (`own1`, `own2`): their noise parts are independent and zero-mean, since the noise has no
// direction. (Subtracting a noise tensor estimated from the difference of the two instead leaves
// the noise's fluctuations in each window, and |anisotropy| turns them into coherence: with the
// references' noise, +0.07 on a picture whose true value is 0.49.) A window whose noise-free energy
// or squared anisotropy comes out at or below 0 has no structure left and adds nothing to the
// anisotropy; its energy, also estimated, still counts in the denominator.
GradientStats gradient_stats(const Tensor& energy, const Tensor* own1, const Tensor* own2, int r) {
  const bool denoised = own1 != nullptr;
  auto anis = [](double a, double b, double c) { return Anisotropy{a - c, 2 * b}; };
  auto anis2 = [&](const Anisotropy& x, const Anisotropy& y) { return std::max(0.0, x.dot(y)); };
  const double tr = energy.sxx + energy.syy;
  if (!(tr > 0)) return {kNaN, kNaN, kNaN};
  GradientStats g;
  const Anisotropy ge = anis(energy.sxx, energy.sxy, energy.syy);
  const double g2 = denoised
                        ? anis2(anis(own1->sxx, own1->sxy, own1->syy), anis(own2->sxx, own2->sxy, own2->syy))
                        : ge.dot(ge);
  g.coherence = std::min(1.0, std::sqrt(g2) / tr);
  const double grad_deg = 0.5 * std::atan2(ge.v, ge.u) * 180.0 / std::numbers::pi;
  g.orientation_deg = std::fmod(grad_deg + 90.0 + 360.0, 180.0);
  auto window = [r](const Tensor& t) {
    return std::array<Plane, 3>{box_filter(t.xx, r), box_filter(t.xy, r), box_filter(t.yy, r)};
  };
  const auto le = window(energy);
  std::array<Plane, 3> l1, l2;
  if (denoised) l1 = window(*own1), l2 = window(*own2);
  double num = 0, den = 0;
  for (size_t i = 0; i < energy.used->size(); ++i) {
    if (energy.used->v[i] == 0) continue;
    const double e = le[0].v[i] + le[2].v[i];
    const Anisotropy a = anis(le[0].v[i], le[1].v[i], le[2].v[i]);
    const double a2 =
        denoised ? anis2(anis(l1[0].v[i], l1[1].v[i], l1[2].v[i]), anis(l2[0].v[i], l2[1].v[i], l2[2].v[i]))
                 : a.dot(a);
    if (e > 0) num += std::min(e, std::sqrt(a2));
    den += e;
  }
  g.local_coherence = den > 0 ? num / den : kNaN;
  return g;
}

// Strand contrast and gradient statistics: the high-passed premultiplied luminance over the
// covered interior (pixels whose whole scale window is covered, so the silhouette's own edge does
// not count; the covered pixels when there is no interior). With a twin (the same picture
// rendered again with another noise seed) the noise's share is taken out: the two renders'
// noise is independent, so half the energy of the difference of their high-passes is the noise's
// energy in one, E|hp|^2 = E|signal|^2 + E|noise|^2; the structure tensor comes from the cross
// products of the two renders' gradients (gradient_stats says why).
void structure_stats(const Prepared& p, const Prepared* twin, const CompareOptions& o, ImageStats& s) {
  const int w = p.lum.width, h = p.lum.height, r = o.scale_px / 2;
  const Plane full = box_filter(p.covered, r);
  Plane interior(w, h);
  size_t n = 0;
  for (size_t i = 0; i < interior.size(); ++i)
    if (p.covered.v[i] > 0 && full.v[i] >= 1.0f - 1e-5f) interior.v[i] = 1, ++n;
  if (n == 0) interior = p.covered, n = p.covered_px;
  if (n == 0) {
    s.strand_contrast = s.strand_contrast_raw = kNaN;
    s.gradients = {kNaN, kNaN, kNaN};
    return;
  }
  const Plane hp = high_pass(p, r);
  Plane hp_twin;
  if (twin) hp_twin = high_pass(*twin, r);
  double e2 = 0, en = 0, mean = 0;
  for (size_t i = 0; i < hp.size(); ++i)
    if (interior.v[i] > 0) {
      e2 += double(hp.v[i]) * hp.v[i], mean += p.premul.v[i];
      // (hp - hp_twin) / sqrt 2 is one render's noise, in distribution: half the energy of the
      // difference is the noise's.
      if (twin) en += 0.5 * double(hp.v[i] - hp_twin.v[i]) * (hp.v[i] - hp_twin.v[i]);
    }
  mean /= double(n);
  s.strand_contrast_raw = mean > 0 ? std::sqrt(e2 / double(n)) / mean : kNaN;
  s.noise_fraction = twin && e2 > 0 ? std::min(1.0, en / e2) : kNaN;
  s.strand_contrast = mean > 0 ? std::sqrt(std::max(0.0, e2 - en) / double(n)) / mean : kNaN;

  const Gradients g = gradients_of(hp, interior);
  if (!twin) {
    s.gradients = gradient_stats(tensor_of(g, g), nullptr, nullptr, r);
    return;
  }
  const Gradients gt = gradients_of(hp_twin, interior);
  const Tensor own = tensor_of(g, g), own_twin = tensor_of(gt, gt);
  s.gradients = gradient_stats(tensor_of(g, gt), &own, &own_twin, r);
}

ImageStats image_stats(const Prepared& p, const Prepared* twin, const CompareOptions& o,
                       std::vector<float>& sorted) {
  ImageStats s;
  s.key = p.key;
  s.covered_px = p.covered_px;
  double sl = 0, sc = 0;
  for (size_t i = 0; i < p.lum.size(); ++i) sl += p.premul.v[i], sc += p.cov.v[i];
  s.mean_luminance = sc > 0 ? sl / sc : kNaN;
  structure_stats(p, twin, o, s);
  sorted = covered_values(p);
  for (size_t k = 0; k < kQuantileLevels.size(); ++k)
    s.quantiles[k] = quantile_sorted(sorted, kQuantileLevels[k]);
  for (size_t i = 0; i < p.lum.size(); ++i)
    if (p.covered.v[i] > 0 && p.lum.v[i] < o.black_threshold) ++s.black_px;
  s.black_fraction = p.covered_px ? double(s.black_px) / double(p.covered_px) : kNaN;
  return s;
}

// Soft IoU sum(min) / sum(max) over the pixels where `where` is non-zero (all when null).
double soft_iou(const Plane& a, const Plane& b, const Plane* where) {
  double mn = 0, mx = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (where && where->v[i] == 0) continue;
    mn += std::min(a.v[i], b.v[i]);
    mx += std::max(a.v[i], b.v[i]);
  }
  return mx > 0 ? mn / mx : kNaN;
}

}  // namespace

CoverageKey parse_coverage_key(const std::string& text) {
  CoverageKey k;
  if (text == "auto") {
    k.mode = CoverageKey::Mode::Auto;
  } else if (text == "alpha") {
    k.mode = CoverageKey::Mode::Alpha;
  } else if (text == "none") {
    k.mode = CoverageKey::Mode::None;
  } else if (text.size() == 7 && text[0] == '#' &&
             text.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos) {
    k.mode = CoverageKey::Mode::Color;
    const unsigned long v = std::stoul(text.substr(1), nullptr, 16);
    k.color = Vec3(float(v >> 16 & 255u), float(v >> 8 & 255u), float(v & 255u)) / 255.0f;
  } else {
    throw UsageError("--key: expected auto, alpha, none or #rrggbb, got '" + text + "'");
  }
  return k;
}

Image coverage_of(const Image& image, const CoverageKey& key, std::string* used) {
  const int w = image.width(), h = image.height(), c = image.channels();
  Image cov(w, h, 1, 1.0f);
  CoverageKey::Mode mode = key.mode;
  Vec3 color = key.color;
  if (mode == CoverageKey::Mode::Auto) {
    bool partial = false;
    if (has_alpha(image))
      for (size_t i = 0; i < image.pixel_count() && !partial; ++i)
        partial = image.data()[i * c + c - 1] < 1.0f;
    if (partial)
      mode = CoverageKey::Mode::Alpha;
    else if (border_color(image, color))
      mode = CoverageKey::Mode::Color;
    else
      mode = CoverageKey::Mode::None;
  }
  if (mode == CoverageKey::Mode::Alpha && !has_alpha(image)) mode = CoverageKey::Mode::None;
  switch (mode) {
    case CoverageKey::Mode::Alpha:
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) cov.at(x, y, 0) = std::clamp(image.at(x, y, c - 1), 0.0f, 1.0f);
      if (used) *used = "alpha";
      break;
    case CoverageKey::Mode::Color:
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const Vec3 rgb = rgb_of(image.pixel(x, y), c);
          float d = 0;
          for (int k = 0; k < 3; ++k)
            d = std::max(d, std::abs(linear_to_srgb(std::clamp(rgb[k], 0.0f, 1.0f)) - color[k]));
          const float alpha = has_alpha(image) ? std::clamp(image.at(x, y, c - 1), 0.0f, 1.0f) : 1.0f;
          cov.at(x, y, 0) = d <= key.tolerance ? 0.0f : alpha;
        }
      if (used) *used = "key " + hex_color(color);
      break;
    default:
      if (used) *used = "none";
      break;
  }
  return cov;
}

CompareResult compare_images(const NamedImage& a, const NamedImage& b, const NamedImage* body,
                             const CompareOptions& o, const NamedImage* twin, const NamedImage* twin_a) {
  check_options(o);
  check_same_size(a, b);
  if (body) check_same_size(a, *body);
  if (twin) check_same_size(a, *twin);
  if (twin_a) check_same_size(a, *twin_a);
  // Working set: the three images' planes and the filters' temporaries, about 48 floats a pixel.
  check_allocation(checked_mul(a.image.pixel_count(), 48 * sizeof(float)), "comparing these images");
  const Prepared pa = prepare(a, o), pb = prepare(b, o);
  const std::optional<Prepared> pt = twin ? std::optional<Prepared>(prepare(*twin, o)) : std::nullopt,
                                pta = twin_a ? std::optional<Prepared>(prepare(*twin_a, o)) : std::nullopt;
  CompareResult r;
  r.width = a.image.width(), r.height = a.image.height();
  std::vector<float> sa, sb;
  r.a = image_stats(pa, pta ? &*pta : nullptr, o, sa);
  r.b = image_stats(pb, pt ? &*pt : nullptr, o, sb);

  r.coverage_iou = soft_iou(pa.cov, pb.cov, nullptr);
  // The band around the body's outline (or the reference's).
  Plane mask = pb.covered;
  if (body) {
    const Prepared pbody = prepare(*body, o);
    r.body_key = pbody.key;
    mask = pbody.covered;
    r.band_from_body = true;
    for (size_t i = 0; i < mask.size(); ++i)
      if (mask.v[i] == 0) r.beyond_body_a += pa.cov.v[i], r.beyond_body_b += pb.cov.v[i];
  }
  const Plane dist = distance_to(outline(mask));
  Plane band(mask.width, mask.height);
  for (size_t i = 0; i < band.size(); ++i)
    if (dist.v[i] <= float(o.band_px)) band.v[i] = 1, ++r.band_px;
  r.band_iou = r.band_px ? soft_iou(pa.cov, pb.cov, &band) : kNaN;

  r.ssim = ssim_at(pa, pb, 1, o.covered_threshold);
  r.ssim_lowpass = ssim_at(pa, pb, o.scale_px, o.covered_threshold);
  r.ssim_coarse = ssim_at(pa, pb, o.coarse_px, o.covered_threshold);

  r.mean_luminance_ratio = ratio(r.a.mean_luminance, r.b.mean_luminance);
  r.strand_contrast_ratio = ratio(r.a.strand_contrast, r.b.strand_contrast);
  r.coherence_diff = r.a.gradients.coherence - r.b.gradients.coherence;
  r.local_coherence_diff = r.a.gradients.local_coherence - r.b.gradients.local_coherence;
  const double dori = std::abs(r.a.gradients.orientation_deg - r.b.gradients.orientation_deg);
  r.orientation_diff_deg = std::min(dori, 180.0 - dori);

  // Wasserstein-1 of the covered luminance distributions, through 1000 quantiles.
  if (!sa.empty() && !sb.empty()) {
    double w1 = 0, mean_b = 0;
    constexpr int kSteps = 1000;
    for (int i = 0; i < kSteps; ++i) {
      const double q = (i + 0.5) / kSteps;
      w1 += std::abs(quantile_sorted(sa, q) - quantile_sorted(sb, q));
    }
    for (float v : sb) mean_b += v;
    mean_b /= double(sb.size());
    r.luminance_w1 = ratio(w1 / kSteps, mean_b);
  } else {
    r.luminance_w1 = kNaN;
  }

  // Dark outliers: darker than the reference's 1 % quantile where the reference is not dark nearby.
  r.dark_threshold = quantile_sorted(sb, 0.01);
  if (std::isfinite(r.dark_threshold)) {
    const float t = float(r.dark_threshold);
    Plane dark_b(mask.width, mask.height);
    for (size_t i = 0; i < dark_b.size(); ++i)
      if (pb.covered.v[i] > 0 && pb.lum.v[i] < t) dark_b.v[i] = 1;
    const Plane near = max_filter(dark_b, o.dark_radius_px);
    for (size_t i = 0; i < near.size(); ++i)
      if (pa.covered.v[i] > 0 && pa.lum.v[i] < t && near.v[i] == 0) ++r.dark_outliers_px;
  }
  r.dark_outliers_fraction = pa.covered_px ? double(r.dark_outliers_px) / double(pa.covered_px) : kNaN;
  return r;
}

Image difference_image(const NamedImage& a, const NamedImage& b, const CompareOptions& o, float gain) {
  check_options(o);
  check_same_size(a, b);
  const Prepared pa = prepare(a, o), pb = prepare(b, o);
  const Plane da = display(pa.premul), db = display(pb.premul);
  Image out(da.width, da.height, 3);
  const Vec3 brighter(1.0f, 0.55f, 0.1f), darker(0.1f, 0.45f, 1.0f);
  for (int y = 0; y < da.height; ++y)
    for (int x = 0; x < da.width; ++x) {
      const float d = da.at(x, y) - db.at(x, y);
      const Vec3 c = (d > 0 ? brighter : darker) * std::min(1.0f, std::abs(d) * gain);
      float* px = out.pixel(x, y);
      for (int k = 0; k < 3; ++k) px[k] = srgb_to_linear(c[k]);  // written back as these sRGB values
    }
  return out;
}

}  // namespace pelt::metrics
