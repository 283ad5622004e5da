#include <pelt/render/unit_selector.h>

#include <pelt/material/view_select.h>

#include <algorithm>

namespace pelt {

ImageChoice UnitSelector::select(const Vec3& n, const Vec3& t, const Vec3& v) const {
  // An isotropic unit's selection reads theta only (nearest and blended): skip phi's atan2.
  const TiltFrame frame = make_tilt_frame(t, n);
  ViewAngles a;
  if (unit_.kind == UnitKind::Isotropic)
    a.theta = view_theta(frame, v), a.phi = 0.0f;
  else
    a = view_angles(frame, v);
  const ViewChoice c = choose_views(unit_, mode_, a.theta, a.phi);
  ImageChoice out;
  out.count = uint8_t(std::max(1, c.count));
  for (int i = 0; i < c.count; ++i) {
    out.image[i] = uint16_t(c.views[size_t(i)].index);
    out.weight[i] = c.views[size_t(i)].weight;
  }
  return out;
}

}  // namespace pelt
