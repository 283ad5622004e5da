// libFuzzer target: glTF 2.0 (.gltf JSON with data: URIs, and .glb containers). Buffer files
// resolve against a folder that does not exist, so an input never reads the disk's files.
#include <pelt/geometry/mesh.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_gltf(bytes, "fuzz.gltf", "/nonexistent/pelt-fuzz"))
