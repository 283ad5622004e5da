// libFuzzer target: a material unit's unit.json. View images are not read from disk: every view
// gets the same small gray + alpha image, so the whole of parse_unit and finalize runs.
#include <pelt/material/unit_storage.h>

#include "fuzz.h"

namespace {
pelt::Image stand_in(const std::filesystem::path&) {
  pelt::Image img(8, 12, 2);
  for (size_t i = 0; i < img.data().size(); ++i) img.data()[i] = float(i % 7) / 6.0f;
  return img;
}
}  // namespace

PELT_FUZZ_TARGET(pelt::parse_unit(bytes, "fuzz/unit.json", "/nonexistent/pelt-fuzz", stand_in))
