// libFuzzer target: Wavefront OBJ text.
#include <pelt/geometry/mesh.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_obj(bytes, "fuzz.obj"))
