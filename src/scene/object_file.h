#pragma once
// The scene file's objects, transforms, maps and grooms (scene/object_desc.h), read apart from
// the other sections (scene_file.cpp calls read_objects once).

#include <pelt/io/json_reader.h>
#include <pelt/scene/scene_desc.h>

namespace pelt {

// Reads `objects`, or the single-object form (`mesh` as a path or an object, and the optional
// `transform`, `maps` and `groom`) from the scene's top level `r` into s.objects and s.mesh.
void read_objects(JsonReader& r, SceneDesc& s);

}  // namespace pelt
