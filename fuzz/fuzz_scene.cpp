// libFuzzer target: scene JSON (parse_scene_text: JSON syntax, types, ranges, unknown keys).
#include <pelt/scene/scene_desc.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_scene_text(bytes, "fuzz.json", "/nonexistent/pelt-fuzz"))
