// pelt strands info FILE: what a TressFX (.tfx) strand file holds.
#include <pelt/strands/tfx.h>

#include "commands.h"

#include <algorithm>
#include <cstdio>

namespace pelt::cli {

namespace {
void register_strands(CLI::App& app) {
  auto* strands = app.add_subcommand("strands", "Strand files (TressFX .tfx): info");
  strands->require_subcommand(1);
  auto* sub = strands->add_subcommand("info", "Print a .tfx file's strand count, points, bounds and lengths");
  static std::string path;
  sub->add_option("FILE", path, "TressFX .tfx strand file")->required();
  sub->callback([] {
    const StrandSet s = load_tfx(path);
    const size_t n = s.strand_count();
    double total = 0, lo = 0, hi = 0;
    for (size_t i = 0; i < n; ++i) {
      const double len = s.strand_length(i);
      total += len;
      lo = i == 0 ? len : std::min(lo, len);
      hi = i == 0 ? len : std::max(hi, len);
    }
    std::printf("strands:     %s\n", path.c_str());
    std::printf("version:     %g (TressFX)\n", double(s.version));
    std::printf("count:       %zu strands\n", n);
    std::printf("points:      %zu per strand, %zu in all\n", s.points_per_strand, s.points.size());
    std::printf("bounds:      [%g, %g, %g] .. [%g, %g, %g]\n", s.min.x, s.min.y, s.min.z, s.max.x, s.max.y,
                s.max.z);
    std::printf("length:      %g min, %g mean, %g max\n", lo, total / double(n), hi);
    std::printf("zero-length: %zu strands\n", s.zero_length);
  });
}
Registration reg(45, register_strands);
}  // namespace

}  // namespace pelt::cli
