#!/usr/bin/env bash
# Regenerates the bundled material units (data/units/) with `pelt unit synth`, and their contact
# sheet (docs/images/units_contact_sheet.png) with `pelt unit sheet`. Usage:
#   bash scripts/make_units.sh [path/to/pelt]     (default: build/pelt)
set -euo pipefail
cd "$(dirname "$0")/.."
pelt="${1:-build/pelt}"
mkdir -p data/units docs/images
"$pelt" unit synth --preset fur --fibre chiang --angles 160,130,90,40,10 --size 128 --seed 1 --force -o data/units/fur
"$pelt" unit synth --preset carpet --fibre chiang --angles 160,130,90,40,10 --size 128 --seed 1 --force -o data/units/carpet
"$pelt" unit synth --preset towel --fibre chiang --angles 160,130,90,40,10 --size 128 --seed 1 --force -o data/units/towel
"$pelt" unit synth --preset fur --fibre chiang --angles 160,130,90,40,10 --phi 0,90,180,270 --size 64 --seed 1 --name fur_aniso --force -o data/units/fur_aniso
"$pelt" unit sheet data/units/fur data/units/carpet data/units/towel --height 128 -o docs/images/units_contact_sheet.png
"$pelt" unit sheet data/units/fur_aniso --height 64 --columns 20 -o docs/images/units_fur_aniso.png
# The photograph path on the bundled lemur picture: with its matte, and keyed automatically.
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$pelt" unit from-photos data/photos/lemur.png --angles 90 --matte data/photos/lemur_alpha.png --size 160 \
  --name "lemur matte" -o "$tmp/matte"
"$pelt" unit from-photos data/photos/lemur.png --angles 90 --key auto --size 160 --name "lemur auto" -o "$tmp/auto"
"$pelt" unit sheet "$tmp/matte" "$tmp/auto" --height 160 --no-roots -o docs/images/units_lemur.png
