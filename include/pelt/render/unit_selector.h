#pragma once
// The material unit's view selection (material/view_select.h) behind the micropolygon builder's
// ViewSelector interface: the view is expressed in the point's tilt frame, then matched against
// the unit's sampled views, nearest or blended.

#include <pelt/material/material_unit.h>
#include <pelt/material/view_select.h>
#include <pelt/render/micropolygons.h>

namespace pelt {

class UnitSelector final : public ViewSelector {
 public:
  UnitSelector(const MaterialUnit& unit, UnitSelect mode) : unit_(unit), mode_(mode) {}
  ImageChoice select(const Vec3& n, const Vec3& t, const Vec3& v) const override;

 private:
  const MaterialUnit& unit_;
  UnitSelect mode_;
};

}  // namespace pelt
