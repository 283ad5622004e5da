#!/usr/bin/env bash
# Regenerates docs/gallery/: every scene in examples/ rendered, and strips that show what the
# main options do. Needs a built pelt (build/pelt) and ImageMagick's `convert` for the strips.
set -euo pipefail
cd "$(dirname "$0")/.."
pelt=${PELT:-build/pelt}
out=docs/gallery
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for scene in examples/*.json; do
  name=$(basename "$scene" .json)
  "$pelt" render "$scene" -o "$out/$name.png" -q
done

# strip NAME LABEL1 "SETS1" LABEL2 "SETS2" ...: the default scene (or $scene) rendered with each
# set of overrides, side by side, labelled.
strip() {
  local name=$1; shift
  local files=()
  local i=0
  while [ $# -gt 0 ]; do
    local label=$1 sets=$2; shift 2
    local args=()
    for s in $sets; do args+=(--set "$s"); done
    "$pelt" render "${scene:-examples/bunny_fur.json}" --width 384 --height 384 "${args[@]}" -o "$tmp/$name-$i.png" -q
    convert "$tmp/$name-$i.png" -gravity south -background '#222' -fill white -pointsize 16 -splice 0x24 \
      -annotate +0+4 "$label" "$tmp/$name-$i-l.png"
    files+=("$tmp/$name-$i-l.png")
    i=$((i + 1))
  done
  convert "${files[@]}" +append "$out/$name.png"
}

if command -v convert >/dev/null && convert -version 2>/dev/null | grep -q ImageMagick; then
  strip thresholds "1 threshold (0.5)" "pattern.thresholds=[0.5]" "3 thresholds averaged" "pattern.thresholds=[0.4,0.5,0.6]"
  strip selection "nearest view (paper)" "unit.select=nearest camera.azimuth_deg=35" \
    "blended views" "unit.select=blend camera.azimuth_deg=35"
  strip prepass "no depth prepass" "micropolygons.depth_prepass=false" "depth prepass (default)" "micropolygons.depth_prepass=true"
  strip culling "back-facing points drawn" "micropolygons.cull_backfacing=false camera.elevation_deg=40" "culled (default)" "micropolygons.cull_backfacing=true camera.elevation_deg=40"
  strip anchor "centred quads (paper)" "micropolygons.anchor=center" "root on the point" "micropolygons.anchor=base"
  strip sampling "random points" "sampling.method=random" "blue-noise points (default)" "sampling.method=blue_noise"
  strip composite "per pixel" "composite=per_pixel" "per image" "composite=per_image btf.offset=0"
  scene=examples/fig6_btf.json strip shading "BTF per pixel" "btf.shading_rate=1" \
    "2x2 blocks" "btf.shading_rate=2" "8-pixel lattice (default)" "btf.shading_rate=8"
  strip elevation "elevation 10°" "tilt.elevation_deg=10" "30° (paper)" "tilt.elevation_deg=30" "60°" "tilt.elevation_deg=60"
else
  echo "gallery: ImageMagick not found; skipped the comparison strips (apt-get install imagemagick)" >&2
fi
echo "gallery: wrote $out/"
