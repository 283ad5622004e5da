#pragma once
// Material units on disk: a folder holding `unit.json` and one PNG per view (gray + alpha:
// 8-bit sRGB-encoded gray, linear alpha). The schema, key by key (docs/units.md has it in full):
//
//   {
//     "version": 1,                       optional; 1 is the only version
//     "name": "fur",                      optional; default: the folder's name
//     "description": "...",               optional
//     "kind": "isotropic",                "isotropic" or "anisotropic"
//     "views": [                          at least one; no two with the same direction
//       {"image": "view00_t160.png",      a PNG in the folder (or a path relative to it)
//        "theta_deg": 160,                angle between the tilt direction and the view, [0, 180]
//        "phi_deg": 90,                   azimuth around the tilt axis, [0, 360]; anisotropic only
//        "root": [0.5, 0.1],              where the root sits, texture (u, v) in [0, 1]; default
//                                         [0.5, 0]
//        "aspect": 0.75,                  footprint width / height; default: the image's
//        "source": "lemur.png",           optional provenance: the picture it came from
//        "crop": [x, y, w, h]}            optional provenance: the rectangle cut from it (pixels)
//     ]
//   }
//
// The conventions of angles, image axes and texture coordinates are in material_unit.h.

#include <pelt/material/material_unit.h>

#include <filesystem>
#include <functional>
#include <string>

namespace pelt {

// At most this many views per unit (unit.json is refused beyond it, before any image is read).
inline constexpr size_t kMaxUnitViews = 4096;

// Reads a unit folder (or its unit.json) and finalizes the unit. Throws InputError naming
// unit.json and the key path for a malformed file, naming the image for a missing or unreadable
// image, and for duplicate views.
MaterialUnit load_unit(const std::filesystem::path& dir);

// The same from unit.json text already in memory (`json_file` names it in messages, `dir` is the
// folder image paths resolve against); each view's image is loaded through `read_view_image`
// (load_unit passes read_image; the fuzzer a stand-in that reads nothing).
using UnitImageReader = std::function<Image(const std::filesystem::path&)>;
MaterialUnit parse_unit(const std::string& json_text, const std::string& json_file,
                        const std::filesystem::path& dir, const UnitImageReader& read_view_image);

// Writes `unit` as a folder `dir` (images and unit.json), assembled in a temporary folder beside
// it and renamed into place, so a failed run leaves `dir` as it was. An existing `dir` is
// replaced only when it is empty or a unit folder (holds unit.json) and none of its files was
// read by this run; otherwise InputError. Image names are made from the view index and angles.
void save_unit(const MaterialUnit& unit, const std::filesystem::path& dir);

// The checks save_unit makes of `dir` before writing, for callers to make before the work: its
// parent folder exists and an existing `dir` is one save_unit may replace. Throws InputError.
// Returns whether `dir` exists and holds a unit (so replacing it loses one).
bool check_unit_destination(const std::filesystem::path& dir);

}  // namespace pelt
