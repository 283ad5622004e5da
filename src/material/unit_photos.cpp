// Material units from photographs: keying, unmixing, cropping around the root, resizing.
#include <pelt/material/unit_photos.h>

#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/core/rng.h>
#include <pelt/core/text.h>
#include <pelt/io/image_io.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fs = std::filesystem;

namespace pelt {

namespace {

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

Vec3 srgb_of(const float* p) {
  return {linear_to_srgb(p[0]), linear_to_srgb(p[1]), linear_to_srgb(p[2])};
}

// Keying features: sRGB-encoded lightness and two opponent chroma axes weighted up, so that a dark
// green backdrop and black fur (close in lightness, apart in hue) are told apart.
constexpr float kChroma = 3.0f;
Vec3 feature_of(const float* p) {
  const Vec3 s = srgb_of(p);
  return {(s.x + s.y + s.z) / 3.0f, kChroma * (s.x - s.y), kChroma * (0.5f * (s.x + s.y) - s.z)};
}

// 4-connected components of `mask`; returns labels (-1 outside the mask) and component sizes.
std::vector<int> components(const std::vector<uint8_t>& mask, int w, int h, std::vector<size_t>& sizes,
                            std::vector<uint8_t>& touches_border) {
  std::vector<int> label(mask.size(), -1);
  std::vector<int> stack;
  sizes.clear();
  touches_border.clear();
  for (int start = 0; start < w * h; ++start) {
    if (!mask[size_t(start)] || label[size_t(start)] >= 0) continue;
    const int id = int(sizes.size());
    size_t n = 0;
    bool border = false;
    stack.push_back(start);
    label[size_t(start)] = id;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      ++n;
      const int x = p % w, y = p / w;
      border = border || x == 0 || y == 0 || x == w - 1 || y == h - 1;
      const int nb[4] = {x > 0 ? p - 1 : -1, x + 1 < w ? p + 1 : -1, y > 0 ? p - w : -1,
                         y + 1 < h ? p + w : -1};
      for (int q : nb) {
        if (q >= 0 && mask[size_t(q)] && label[size_t(q)] < 0) {
          label[size_t(q)] = id;
          stack.push_back(q);
        }
      }
    }
    sizes.push_back(n);
    touches_border.push_back(border);
  }
  return label;
}

}  // namespace

Vec3 parse_hex_color(const std::string& text) {
  std::string s = text;
  if (!s.empty() && s[0] == '#') s = s.substr(1);
  auto bad = [&]() -> Vec3 {
    throw UsageError("--key: expected auto, alpha or a colour #rrggbb, got " + quote_bytes(text));
  };
  if (s.size() != 6) return bad();
  Vec3 c;
  for (int i = 0; i < 3; ++i) {
    int v = 0;
    for (int k = 0; k < 2; ++k) {
      const char ch = s[size_t(2 * i + k)];
      int d = -1;
      if (ch >= '0' && ch <= '9') d = ch - '0';
      if (ch >= 'a' && ch <= 'f') d = ch - 'a' + 10;
      if (ch >= 'A' && ch <= 'F') d = ch - 'A' + 10;
      if (d < 0) return bad();
      v = v * 16 + d;
    }
    c[i] = float(v) / 255.0f;
  }
  return c;
}

Image key_color(const Image& rgb, const Vec3& key_srgb, float tolerance, float softness) {
  PELT_CHECK(rgb.channels() == 3);
  Image a(rgb.width(), rgb.height(), 1);
  for (size_t p = 0; p < rgb.pixel_count(); ++p) {
    const float d = glm::length(srgb_of(rgb.data().data() + 3 * p) - key_srgb);
    a.data()[p] = smoothstep(tolerance, tolerance + softness, d);
  }
  return a;
}

namespace {

// A colour model: k-means clusters (k-means++ seeding, deterministic) of feature samples, each
// with its covariance (plus a floor: no colour region is perfectly uniform) and mean linear RGB.
struct ColorModel {
  struct Cluster {
    Vec3 mean;
    Mat3 inv;
    Vec3 rgb;
    double share;
  };
  std::vector<Cluster> clusters;

  // Fits up to `k` clusters; clusters holding less than `min_share` of the samples are dropped
  // (the largest is always kept).
  void fit(const std::vector<Vec3>& f, const std::vector<Vec3>& rgb, int k, double min_share) {
    clusters.clear();
    if (f.empty()) return;
    k = int(std::min<size_t>(size_t(k), f.size()));
    Rng rng(7);
    std::vector<Vec3> mean{f[rng.below(uint32_t(f.size()))]};
    std::vector<float> d2(f.size());
    while (int(mean.size()) < k) {
      double total = 0;
      for (size_t i = 0; i < f.size(); ++i) {
        float best = 1e30f;
        for (const Vec3& m : mean) best = std::min(best, glm::dot(f[i] - m, f[i] - m));
        d2[i] = best, total += best;
      }
      if (!(total > 0)) break;
      double r = rng.uniform_double() * total;
      size_t pick = 0;
      for (; pick + 1 < f.size(); ++pick) {
        r -= d2[pick];
        if (r <= 0) break;
      }
      mean.push_back(f[pick]);
    }
    k = int(mean.size());
    std::vector<int> assign(f.size(), 0);
    for (int iter = 0; iter < 20; ++iter) {
      for (size_t i = 0; i < f.size(); ++i) {
        float best = 1e30f;
        for (int c = 0; c < k; ++c) {
          const float d = glm::dot(f[i] - mean[size_t(c)], f[i] - mean[size_t(c)]);
          if (d < best) best = d, assign[i] = c;
        }
      }
      std::vector<DVec3> sum(size_t(k), DVec3(0.0));
      std::vector<size_t> n(size_t(k), 0);
      for (size_t i = 0; i < f.size(); ++i) sum[size_t(assign[i])] += DVec3(f[i]), ++n[size_t(assign[i])];
      for (int c = 0; c < k; ++c)
        if (n[size_t(c)]) mean[size_t(c)] = Vec3(sum[size_t(c)] / double(n[size_t(c)]));
    }
    std::vector<glm::dmat3> cov(size_t(k), glm::dmat3(0.0));
    std::vector<DVec3> lin(size_t(k), DVec3(0.0));
    std::vector<size_t> n(size_t(k), 0);
    for (size_t i = 0; i < f.size(); ++i) {
      const DVec3 d = DVec3(f[i] - mean[size_t(assign[i])]);
      cov[size_t(assign[i])] += glm::outerProduct(d, d);
      lin[size_t(assign[i])] += DVec3(rgb[i]);
      ++n[size_t(assign[i])];
    }
    size_t largest = 0;
    for (int c = 0; c < k; ++c) largest = std::max(largest, n[size_t(c)]);
    for (int c = 0; c < k; ++c) {
      if (n[size_t(c)] == 0) continue;
      const double share = double(n[size_t(c)]) / double(f.size());
      if (share < min_share && n[size_t(c)] != largest) continue;
      glm::dmat3 m = n[size_t(c)] > 1 ? cov[size_t(c)] / double(n[size_t(c)] - 1) : glm::dmat3(0.0);
      for (int j = 0; j < 3; ++j) m[j][j] += 0.01 * 0.01;
      clusters.push_back(
          {mean[size_t(c)], Mat3(glm::inverse(m)), Vec3(lin[size_t(c)] / double(n[size_t(c)])), share});
    }
  }

  // Mahalanobis distance to the nearest cluster, and its index.
  float distance(const Vec3& x, size_t& index) const {
    float best = 1e30f;
    index = 0;
    for (size_t c = 0; c < clusters.size(); ++c) {
      const Vec3 d = x - clusters[c].mean;
      const float m = glm::dot(d, clusters[c].inv * d);
      if (m < best) best = m, index = c;
    }
    return std::sqrt(std::max(0.0f, best));
  }
};

// Clean up: specks away from the material go, small enclosed holes are filled.
void clean_matte(Image& alpha) {
  const int w = alpha.width(), h = alpha.height();
  std::vector<uint8_t> mask(alpha.pixel_count());
  for (size_t p = 0; p < mask.size(); ++p) {
    float& a = alpha.data()[p];
    a = a > 0.05f ? a : 0.0f;  // the faint tail of the soft edge would only spread the crop
    mask[p] = a > 0.0f;
  }
  std::vector<size_t> sizes;
  std::vector<uint8_t> border;
  std::vector<int> label = components(mask, w, h, sizes, border);
  size_t biggest = 0;
  for (size_t s : sizes) biggest = std::max(biggest, s);
  for (size_t p = 0; p < mask.size(); ++p)
    if (label[p] >= 0 && sizes[size_t(label[p])] * 20 < biggest) alpha.data()[p] = 0.0f, mask[p] = 0;
  for (uint8_t& m : mask) m = !m;
  label = components(mask, w, h, sizes, border);
  const size_t small_hole = std::max<size_t>(16, alpha.pixel_count() / 500);
  for (size_t p = 0; p < mask.size(); ++p) {
    const int l = label[p];
    if (l >= 0 && !border[size_t(l)] && sizes[size_t(l)] <= small_hole) alpha.data()[p] = 1.0f;
  }
}

}  // namespace

BorderKey key_border(const Image& rgb) {
  PELT_CHECK(rgb.channels() == 3 && !rgb.empty());
  const int w = rgb.width(), h = rgb.height();
  const int band = std::max(2, int(std::lround(0.04 * std::min(w, h))));
  // Backdrop samples from the top, left and right bands: the material stands on its root at the
  // bottom and may touch the bottom edge (a holder, a stump, the skin).
  std::vector<Vec3> samples, sample_rgb;
  const size_t border_pixels =
      size_t(w) * h - size_t(std::max(0, w - 2 * band)) * size_t(std::max(0, h - band));
  size_t stride = std::max<size_t>(1, border_pixels / 40000), count = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (x >= band && x < w - band && y >= band) continue;
      if (count++ % stride == 0) {
        samples.push_back(feature_of(rgb.pixel(x, y)));
        sample_rgb.push_back(Vec3(rgb.pixel(x, y)[0], rgb.pixel(x, y)[1], rgb.pixel(x, y)[2]));
      }
    }
  // Clusters holding under 4% of the border are taken for material touching the edge.
  ColorModel back;
  back.fit(samples, sample_rgb, 8, 0.04);
  BorderKey out;
  for (const auto& c : back.clusters) out.backdrop.push_back(c.rgb);
  out.alpha = Image(w, h, 1);
  out.background = Image(w, h, 3);
  // First pass: alpha rises with the distance to the nearest backdrop colour.
  constexpr float kLo = 3.0f, kHi = 5.0f;
  std::vector<float> db(rgb.pixel_count());
  std::vector<Vec3> feat(rgb.pixel_count());
  for (size_t p = 0; p < rgb.pixel_count(); ++p) {
    feat[p] = feature_of(rgb.data().data() + 3 * p);
    size_t bi;
    db[p] = back.distance(feat[p], bi);
    out.alpha.data()[p] = smoothstep(kLo, kHi, db[p]);
    for (int j = 0; j < 3; ++j) out.background.data()[3 * p + size_t(j)] = out.backdrop[bi][j];
  }
  // Second pass: the material's own colours, learnt where the first pass is sure, claim the
  // pixels nearer to them than to the backdrop (dark fur in shadow next to a dark backdrop).
  samples.clear(), sample_rgb.clear();
  size_t sure = 0;
  for (size_t p = 0; p < db.size(); ++p) sure += db[p] > kHi + 1.0f;
  stride = std::max<size_t>(1, sure / 40000), count = 0;
  for (size_t p = 0; p < db.size(); ++p) {
    if (!(db[p] > kHi + 1.0f) || count++ % stride != 0) continue;
    samples.push_back(feat[p]);
    sample_rgb.push_back(Vec3(rgb.data()[3 * p], rgb.data()[3 * p + 1], rgb.data()[3 * p + 2]));
  }
  if (samples.size() >= 64) {
    ColorModel fore;
    fore.fit(samples, sample_rgb, 8, 0.0);
    constexpr float kMargin = 1.0f;
    for (size_t p = 0; p < db.size(); ++p) {
      size_t fi;
      const float df = fore.distance(feat[p], fi);
      const float a = smoothstep(-kMargin, kMargin, db[p] - df);
      out.alpha.data()[p] = std::max(out.alpha.data()[p], a);
    }
  }
  clean_matte(out.alpha);
  return out;
}

Image unmix_background(const Image& rgb, const Image& alpha, const Image& bg) {
  PELT_CHECK(rgb.channels() == 3 && alpha.channels() == 1 && bg.channels() == 3);
  Image out = rgb;
  for (size_t p = 0; p < rgb.pixel_count(); ++p) {
    const float a = alpha.data()[p];
    if (!(a > 0.05f && a < 1.0f)) continue;  // below 5% the division only amplifies noise
    for (int c = 0; c < 3; ++c) {
      const size_t i = 3 * p + size_t(c);
      out.data()[i] = std::clamp((rgb.data()[i] - (1.0f - a) * bg.data()[i]) / a, 0.0f, 1.0f);
    }
  }
  return out;
}

CropRect alpha_bounds(const Image& alpha, float threshold) {
  PELT_CHECK(alpha.channels() == 1);
  int x0 = alpha.width(), y0 = alpha.height(), x1 = -1, y1 = -1;
  for (int y = 0; y < alpha.height(); ++y)
    for (int x = 0; x < alpha.width(); ++x)
      if (alpha.at(x, y, 0) > threshold)
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (x1 < 0) return {};
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

double alpha_iou(const Image& a, const Image& b, float threshold) {
  PELT_CHECK(a.channels() == 1 && b.channels() == 1 && a.width() == b.width() && a.height() == b.height());
  size_t inter = 0, uni = 0;
  for (size_t p = 0; p < a.pixel_count(); ++p) {
    const bool x = a.data()[p] > threshold, y = b.data()[p] > threshold;
    inter += x && y, uni += x || y;
  }
  return uni ? double(inter) / double(uni) : 1.0;
}

namespace {

// How --key separates the material from its background.
struct PhotoKey {
  bool automatic = false;         // "auto": the border's colour
  bool alpha = false;             // "alpha": the picture's own alpha channel
  Vec3 srgb{0.0f}, linear{0.0f};  // a colour key
};

PhotoKey photo_key(const std::string& key) {
  PhotoKey k;
  k.automatic = key == "auto", k.alpha = key == "alpha";
  if (!k.automatic && !k.alpha) k.srgb = parse_hex_color(key);
  k.linear = Vec3(srgb_to_linear(k.srgb.x), srgb_to_linear(k.srgb.y), srgb_to_linear(k.srgb.z));
  return k;
}

// A photograph's alpha: its matte file, its alpha channel or a key; `rgb` is unmixed from the
// keyed background. Clamped to [0, 1].
Image photo_alpha(const PhotoView& ph, const PhotoKey& key, const Image& src, Image& rgb) {
  const bool has_alpha = src.channels() == 2 || src.channels() == 4;
  const int w = rgb.width(), h = rgb.height();
  Image alpha(w, h, 1);
  if (!ph.matte.empty()) {
    const Image m = read_image_data(ph.matte);
    if (m.width() != w || m.height() != h) {
      throw InputError(ph.matte.string(), "the matte is " + std::to_string(m.width()) + "x" +
                                              std::to_string(m.height()) + " pixels but its picture " +
                                              ph.image.string() + " is " + std::to_string(w) + "x" +
                                              std::to_string(h));
    }
    alpha = m.converted(1);
  } else if (key.alpha) {
    if (!has_alpha) throw InputError(ph.image.string(), "has no alpha channel to use (--key alpha)");
    for (size_t p = 0; p < src.pixel_count(); ++p)
      alpha.data()[p] = src.data()[p * size_t(src.channels()) + size_t(src.channels() - 1)];
  } else if (key.automatic) {
    BorderKey k = key_border(rgb);
    rgb = unmix_background(rgb, k.alpha, k.background);
    alpha = std::move(k.alpha);
  } else {
    alpha = key_color(rgb, key.srgb);
    Image bg(w, h, 3);
    for (size_t p = 0; p < bg.pixel_count(); ++p)
      for (int c = 0; c < 3; ++c) bg.data()[3 * p + size_t(c)] = key.linear[c];
    rgb = unmix_background(rgb, alpha, bg);
  }
  for (float& a : alpha.data()) a = std::clamp(a, 0.0f, 1.0f);
  return alpha;
}

struct Prepared {
  Image ga;  // gray + alpha at the photo's resolution
  CropRect bounds;
  Vec2 root;  // pixels, x right, y down (continuous: pixel centres at i + 0.5)
};

// The root: --root as a fraction of the picture, else the bottom of the material at the
// alpha-weighted centre of its lowest rows.
Vec2 photo_root(const Image& alpha, const CropRect& bounds, const std::optional<Vec2>& root) {
  if (root) return Vec2(root->x * float(alpha.width()), root->y * float(alpha.height()));
  const int rows = std::max(1, bounds.h / 20), yb = bounds.y + bounds.h;
  double sx = 0, sa = 0;
  for (int y = yb - rows; y < yb; ++y)
    for (int x = bounds.x; x < bounds.x + bounds.w; ++x) {
      const float a = alpha.at(x, y, 0);
      sx += a * (x + 0.5), sa += a;
    }
  return Vec2(float(sa > 0 ? sx / sa : bounds.x + 0.5 * bounds.w), float(yb));
}

Prepared prepare_photo(const PhotoView& ph, const PhotoKey& key, const std::optional<Vec2>& root) {
  const Image src = read_image(ph.image);
  Image rgb = src.converted(3);
  const Image alpha = photo_alpha(ph, key, src, rgb);
  Prepared pr;
  pr.bounds = alpha_bounds(alpha);
  if (pr.bounds.w == 0) {
    throw InputError((ph.matte.empty() ? ph.image : ph.matte).string(),
                     "no material found: every pixel is transparent (alpha <= 2/255)");
  }
  pr.ga = Image(rgb.width(), rgb.height(), 2);
  for (size_t p = 0; p < rgb.pixel_count(); ++p) {
    const float* c = rgb.data().data() + 3 * p;
    pr.ga.data()[2 * p] = gray_from_rgb(c[0], c[1], c[2]);
    pr.ga.data()[2 * p + 1] = alpha.data()[p];
  }
  pr.root = photo_root(alpha, pr.bounds, root);
  return pr;
}

// One crop size for all views: the largest root-centred box around the material, with a margin;
// per view the top and bottom of its box.
struct CommonCrop {
  int cw = 1, ch = 1;
  std::vector<float> top, bottom;
};

CommonCrop common_crop(const std::vector<Prepared>& prep) {
  CommonCrop c;
  c.top.resize(prep.size()), c.bottom.resize(prep.size());
  for (size_t i = 0; i < prep.size(); ++i) {
    const Prepared& p = prep[i];
    const CropRect& b = p.bounds;
    const float margin = 2.0f + 0.03f * float(std::max(b.w, b.h));
    const float half = std::max(p.root.x - float(b.x), float(b.x + b.w) - p.root.x) + margin;
    c.top[i] = std::min(float(b.y), p.root.y) - margin;
    c.bottom[i] = std::max(float(b.y + b.h), p.root.y) + margin;
    c.cw = std::max(c.cw, int(std::ceil(2.0f * half)));
    c.ch = std::max(c.ch, int(std::ceil(c.bottom[i] - c.top[i])));
  }
  return c;
}

// View i: its photo cut to the common box around its root and resized to out_w x out_h.
UnitView cut_view(const PhotoUnitOptions& opt, const Prepared& p, const CommonCrop& c, size_t i, int out_w,
                  int out_h) {
  const int cw = c.cw, ch = c.ch;
  CropRect rect;
  rect.w = cw, rect.h = ch;
  rect.x = int(std::lround(p.root.x - 0.5f * float(cw)));
  rect.y = int(std::lround(0.5f * (c.top[i] + c.bottom[i]) - 0.5f * float(ch)));
  UnitView v;
  v.theta = radians(opt.photos[i].theta_deg);
  v.phi = opt.anisotropic ? radians(opt.photos[i].phi_deg) : 0.0f;
  v.image = resize_image(crop_image(p.ga, rect), out_w, out_h);
  v.root = Vec2(std::clamp((p.root.x - float(rect.x)) / float(cw), 0.0f, 1.0f),
                std::clamp(1.0f - (p.root.y - float(rect.y)) / float(ch), 0.0f, 1.0f));
  v.aspect = float(cw) / float(ch);
  v.source = opt.photos[i].image.filename().string();
  v.crop = rect;
  return v;
}

}  // namespace

MaterialUnit unit_from_photos(const PhotoUnitOptions& opt) {
  if (opt.photos.empty()) throw UsageError("IMAGE: no photographs given");
  if (opt.size < 8 || opt.size > 4096)
    throw UsageError("--size: expected a height in [8, 4096] pixels, got " + std::to_string(opt.size));
  if (opt.root && !(opt.root->x >= 0 && opt.root->x <= 1 && opt.root->y >= 0 && opt.root->y <= 1))
    throw UsageError("--root: expected X,Y as fractions of the picture in [0, 1]");
  const PhotoKey key = photo_key(opt.key);

  std::vector<Prepared> prep;
  Progress progress("unit from-photos", opt.photos.size());
  for (const PhotoView& ph : opt.photos) {
    prep.push_back(prepare_photo(ph, key, opt.root));
    progress.advance();
  }
  progress.finish();

  const CommonCrop crop = common_crop(prep);
  const int out_h = opt.size, out_w = std::max(1, int(std::lround(double(opt.size) * crop.cw / crop.ch)));
  MaterialUnit unit;
  unit.name = opt.name;
  unit.kind = opt.anisotropic ? UnitKind::Anisotropic : UnitKind::Isotropic;
  for (size_t i = 0; i < prep.size(); ++i)
    unit.views.push_back(cut_view(opt, prep[i], crop, i, out_w, out_h));
  std::string about = "from " + std::to_string(prep.size()) + " photograph" + (prep.size() == 1 ? "" : "s");
  about += opt.photos[0].matte.empty() ? " (key " + opt.key + ")" : " (mattes given)";
  unit.description = about;
  unit.finalize("unit from-photos");
  return unit;
}

}  // namespace pelt
