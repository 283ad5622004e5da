#include <pelt/material/material_unit.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <numeric>
#include <sstream>

namespace pelt {

const char* unit_kind_name(UnitKind kind) {
  return kind == UnitKind::Isotropic ? "isotropic" : "anisotropic";
}

ImageAxes unit_image_axes(float theta, float phi) {
  const Vec3 t(0, 0, 1), w(std::cos(phi), std::sin(phi), 0.0f);
  ImageAxes a;
  a.toward_eye = unit_direction(theta, phi);
  a.up = std::sin(theta) * t - std::cos(theta) * w;
  a.right = glm::cross(t, w);
  return a;
}

namespace {
std::string view_label(const MaterialUnit& u, size_t i) {
  std::ostringstream os;
  os << "view " << i << " (theta " << degrees(u.views[i].theta);
  if (u.kind == UnitKind::Anisotropic) os << ", phi " << degrees(u.views[i].phi);
  os << ")";
  return os.str();
}
}  // namespace

void MaterialUnit::finalize(const std::string& file) {
  if (views.empty()) throw InputError(file, "a material unit needs at least one view");
  directions.clear();
  for (size_t i = 0; i < views.size(); ++i) {
    UnitView& v = views[i];
    if (!(v.theta >= 0.0f && v.theta <= kPi + 1e-6f))
      throw InputError(file, view_label(*this, i) + ": theta out of [0, 180]");
    v.theta = std::min(v.theta, kPi);
    if (kind == UnitKind::Isotropic) {
      v.phi = 0.0f;
    } else {
      if (!std::isfinite(v.phi)) throw InputError(file, view_label(*this, i) + ": phi is not finite");
      v.phi = std::fmod(v.phi, 2.0f * kPi);
      if (v.phi < 0.0f) v.phi += 2.0f * kPi;
    }
    if (v.image.empty()) throw InputError(file, view_label(*this, i) + ": empty image");
    if (v.image.channels() != 2) v.image = v.image.converted(2);
    if (!(v.aspect > 0.0f) || !std::isfinite(v.aspect))
      throw InputError(file, view_label(*this, i) + ": aspect must be positive");
    if (!(std::isfinite(v.root.x) && std::isfinite(v.root.y)))
      throw InputError(file, view_label(*this, i) + ": root is not finite");
    directions.push_back(unit_direction(v.theta, v.phi));
  }
  // Duplicate views: the same θ (isotropic) or the same direction (anisotropic, so θ = 0 with two
  // different φ is a duplicate too).
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const bool same = kind == UnitKind::Isotropic ? std::abs(views[i].theta - views[j].theta) < 1e-5f
                                                    : glm::length(directions[i] - directions[j]) < 1e-5f;
      if (same) throw InputError(file, view_label(*this, i) + " duplicates " + view_label(*this, j));
    }
  }
  by_theta.resize(views.size());
  std::iota(by_theta.begin(), by_theta.end(), 0);
  std::stable_sort(by_theta.begin(), by_theta.end(),
                   [&](int a, int b) { return views[a].theta < views[b].theta; });
  std::vector<const Image*> images;
  for (const UnitView& v : views) images.push_back(&v.image);
  texture = UnitTexture(images);
}

void GraySums::add(const Image& gray_alpha) {
  const auto& d = gray_alpha.data();
  for (size_t i = 0; i + 1 < d.size(); i += 2) ga += double(d[i]) * d[i + 1], a += d[i + 1];
}

std::vector<float> normalize_view_gray(MaterialUnit& unit) {
  std::vector<float> factors;
  for (UnitView& v : unit.views) {
    GraySums sums;
    sums.add(v.image);
    const float f = sums.a > 0 && sums.ga > 0 ? float(sums.a / sums.ga) : 1.0f;
    auto& w = v.image.data();
    for (size_t i = 0; i + 1 < w.size(); i += 2) w[i] *= f;
    factors.push_back(f);
  }
  unit.finalize(unit.name.empty() ? "material unit" : unit.name);
  return factors;
}

}  // namespace pelt
