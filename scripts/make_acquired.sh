#!/usr/bin/env bash
# Remakes the bundled data that comes from virtual acquisition (docs/references.md, "Virtual
# acquisition"): for each material below, `pelt acquire` renders the reference grooms' strands
# with Blender's Cycles into a BTF (data/btf/M_acquired.pbtf, K = 1) and, for the materials in
# UNITS, a material unit lit by a white environment alone (data/units/M_acquired). The scenes use
# them by default where they measured closer to the path-traced references (docs/fidelity.md,
# session 9): the fur's BTF and unit, the carpet's and the towel's BTFs (their synthetic units,
# data/units/{carpet,towel}, measured closer than the acquired ones). The synthetic data
# (scripts/make_btfs.sh, make_units.sh) stays as the fallback made without Blender.
# Needs Blender (apt-get install -y --no-install-recommends blender python3-numpy); the tests and
# renders never do. Run from the repository root after building (cmake --build build --target pelt).
# Measured on the 2-core development machine: 46 renders each (the other 35 views are their
# mirrors), about 40 s a material with the strands at the model's radius (session 11; 197-1,074 s
# before, when every strand was 0.005 units thick); a unit 2-16 s.
set -euo pipefail
pelt=${PELT:-build/pelt}
units=" ${UNITS:-fur} "
for m in ${MATERIALS:-fur carpet towel}; do
  unit=()
  [[ "$units" == *" $m "* ]] && unit=(--unit "data/units/${m}_acquired")
  "$pelt" acquire --material "$m" --seed 1 --btf-size 16 --lowpass 1 \
    --pbtf "data/btf/${m}_acquired.pbtf" "${unit[@]}" --force
done
