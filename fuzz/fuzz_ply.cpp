// libFuzzer target: PLY (ascii, binary little and big endian).
#include <pelt/geometry/mesh.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_ply(bytes, "fuzz.ply"))
