// pelt info MESH: what a mesh holds.
#include <pelt/geometry/mesh.h>

#include "commands.h"

#include <cstdio>

namespace pelt::cli {

namespace {
void register_info(CLI::App& app) {
  auto* sub =
      app.add_subcommand("info", "Print a mesh's vertex and face counts, bounds, area and attributes");
  static std::string path;
  static float crease_deg = MeshOptions().crease_deg;
  sub->add_option("MESH", path, "OBJ, PLY, OFF or glTF mesh")->required();
  sub->add_option("--crease-deg", crease_deg,
                  "Computed normals are joined across seams where faces meet at less than this angle "
                  "(scene key mesh.crease_deg; default 60)")
      ->check(CLI::Range(0, 180));
  sub->callback([] {
    const Mesh m = load_mesh(path, MeshOptions{crease_deg});
    const Bounds b = m.bounds();
    std::printf("mesh:       %s\n", path.c_str());
    std::printf("vertices:   %zu\n", m.positions.size());
    std::printf("faces:      %zu triangles\n", m.triangles.size());
    std::printf("bounds:     [%g, %g, %g] .. [%g, %g, %g]\n", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y,
                b.max.z);
    std::printf("length:     %g (largest extent)\n", b.length());
    std::printf("area:       %g\n", m.surface_area());
    std::printf("uvs:        %s\n", m.has_uvs() ? "yes" : "no");
    std::printf("normals:    %s\n", m.normals_from_file ? "from the file" : "computed (angle-weighted)");
    if (!m.normals_from_file)
      std::printf("seams:      %zu positions joined, %zu kept split (creases of %g degrees or more)\n",
                  m.seam_positions_joined, m.crease_positions, double(crease_deg));
    std::printf("tilts:      %s\n", m.tilts.empty() ? "no" : "per vertex, from the file");
    std::printf("degenerate: %zu faces dropped\n", m.degenerate_dropped);
  });
}
Registration reg(10, register_info);
}  // namespace

}  // namespace pelt::cli
