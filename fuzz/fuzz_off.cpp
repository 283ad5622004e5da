// libFuzzer target: OFF text.
#include <pelt/geometry/mesh.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_off(bytes, "fuzz.off"))
