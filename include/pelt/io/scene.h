#pragma once
// Transitional: the scene description moved to scene/scene_desc.h. This header stays only until
// the subcommands in apps/pelt/ include the new one; do not include it from new code.
#include <pelt/scene/scene_desc.h>
