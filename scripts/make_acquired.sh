#!/usr/bin/env bash
# Remakes the bundled data that comes from virtual acquisition (docs/references.md, "Virtual
# acquisition"): for each material below, `pelt acquire` renders the reference grooms' strands
# with Blender's Cycles into a material unit (data/units/M_acquired) and a BTF
# (data/btf/M_acquired.pbtf, K = 1). They sit beside the synthetic data (scripts/make_btfs.sh,
# make_units.sh), which the scenes still use by default (docs/fidelity.md, session 8, says why).
# Needs Blender (apt-get install -y --no-install-recommends blender python3-numpy); the tests and
# renders never do. Run from the repository root after building (cmake --build build --target pelt).
# Measured on the 2-core development machine: fur 46 renders (the other 35 views are their
# mirrors), about 4 minutes unloaded; carpet about 20 s a view (not yet made).
set -euo pipefail
pelt=${PELT:-build/pelt}
for m in ${MATERIALS:-fur}; do
  "$pelt" acquire --material "$m" --seed 1 --btf-size 16 --lowpass 1 \
    --pbtf "data/btf/${m}_acquired.pbtf" --unit "data/units/${m}_acquired" --force
done
