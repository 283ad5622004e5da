#!/usr/bin/env bash
# Remakes the bundled BTFs data/btf/{fur,carpet,towel}.pbtf with `pelt btf synth` (K = 1,
# 64 x 64 pixels per image, seed 1) and the pictures of docs/btf.md. Run from the repository
# root after building (cmake --build build --target pelt).
# The bundled BTFs use the Chiang fibre (--fibre chiang, also the default since session 12): the
# closest of the fibre models to the acquired BTFs (docs/btf.md, "Session 12: the Chiang fibre",
# `pelt btf compare`; Kajiya-Kay is 1.6-1.8 times too bright). The acquired ones are
# data/btf/M_acquired.pbtf (scripts/make_acquired.sh). Remaking the bundled files changes the
# golden images drawn with them.
set -euo pipefail
pelt=${PELT:-build/pelt}
mkdir -p data/btf docs/images
for preset in fur carpet towel; do
  "$pelt" btf synth --preset "$preset" --fibre chiang --lowpass 1 --size 64 --seed 1 --force -o "data/btf/$preset.pbtf"
done
"$pelt" btf table data/btf/fur.pbtf --cell 6 -o docs/images/btf_fur_table.png
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$pelt" btf disc data/btf/fur.pbtf --view 45,0 --marks --size 256 -o "$tmp/a.png"
"$pelt" btf disc data/btf/fur.pbtf --view 45,90 --size 256 -o "$tmp/b.png"
"$pelt" btf disc data/btf/carpet.pbtf --view 45,0 --size 256 -o "$tmp/c.png"
if command -v convert >/dev/null; then
  convert "$tmp/a.png" "$tmp/b.png" "$tmp/c.png" +append docs/images/btf_light_discs.png
fi
