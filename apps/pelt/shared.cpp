// Pieces every command shares (commands.h): output checks made before the work, --force, --preset and
// verbose notes, in one place so every command refuses and reports the same things
// with the same words.
#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>
#include <pelt/material/unit_storage.h>
#include <pelt/scene/frame_renderer.h>

#include "commands.h"

#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace fs = std::filesystem;

namespace pelt::cli {

void add_force_option(CLI::App& sub) {
  sub.add_flag("--force", common().force, "Replace an existing output (refused otherwise)");
}

void add_preset_option(CLI::App& sub, std::string& preset) {
  sub.add_option("--preset", preset, "Material: fur, carpet or towel")
      ->check(CLI::IsMember({"fur", "carpet", "towel"}));
}

void note_inputs(const std::vector<fs::path>& inputs) {
  for (const fs::path& p : inputs) note_input(p);
}

fs::path find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  const std::string dirs = path ? path : "";
  for (size_t at = 0; at <= dirs.size();) {
    const size_t end = std::min(dirs.find(':', at), dirs.size());
    const std::string dir = dirs.substr(at, end - at);
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (access(p.c_str(), X_OK) == 0 && !fs::is_directory(p)) return p;
    at = end + 1;
  }
  return {};
}

std::vector<fs::path> scene_inputs(const SceneDesc& desc, const fs::path& scene_file) {
  std::vector<fs::path> v{scene_file, desc.mesh.path};
  auto add = [&](const fs::path& p) {
    if (!p.empty()) v.push_back(p);
  };
  for (const ObjectDesc& o : desc.objects) {
    add(o.mesh.path), add(o.maps.density), add(o.maps.length), add(o.maps.tilt), add(o.maps.color);
    add(o.groom.strands);
  }
  add(desc.btf.path);
  for (const LightDesc& l : desc.lights) add(l.image);
  return v;
}

void check_output_file(const fs::path& path, std::initializer_list<const char*> extensions, Replace replace) {
  // An input first: `btf import set.zip -o set.zip` says what is really wrong.
  refuse_if_input(path);
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  bool known = false;
  std::string list;
  size_t i = 0;
  for (const char* e : extensions) {
    known = known || ext == e;
    list += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + std::string(e);
    ++i;
  }
  if (!known) {
    throw InputError(path.string(), ext.empty() ? "has no file extension (use " + list + ")"
                                                : "unknown output format '" + ext + "' (use " + list + ")");
  }
  { AtomicOutput probe(path); }  // refuses folders and missing folders; creates nothing
  std::error_code ec;
  if (replace == Replace::WithForce && !common().force && fs::exists(path, ec))
    throw InputError(path.string(), "exists; refusing to replace it (--force replaces it)");
}

void check_output_unit(const fs::path& dir) {
  refuse_if_input(dir);
  const bool is_unit = check_unit_destination(dir);
  if (is_unit && !common().force)
    throw InputError(dir.string(),
                     "is an existing material unit; refusing to replace it (--force replaces it)");
}

void verbose_note(const std::string& line) {
  if (common().verbose) std::fprintf(stderr, "pelt: %s\n", line.c_str());
}

void add_backend_option(CLI::App& sub, std::string& backend) {
  const std::vector<std::string> names = kBackendNames.names();
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  sub.add_option("--backend", backend,
                 "Which renderer draws the frames: " + list + " (gl: OpenGL 4.3+, headless through EGL)")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
}

std::string composite_label(CompositeMode mode) {
  std::string s(kCompositeModeNames.name(mode));
  for (char& c : s)
    if (c == '_') c = ' ';
  return s;
}

}  // namespace pelt::cli
