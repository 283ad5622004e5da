#!/usr/bin/env bash
# Regenerates docs/gallery/: every scene in examples/ rendered, and strips that show what the
# main options do. Needs a built pelt (build/pelt) and ImageMagick's `convert` for the strips.
#
# docs/gallery/manifest.tsv records, for every picture, which region of it which `pelt render`
# arguments draw (FILE X Y W H ARGS, tab-separated, ARGS shell-quoted). The gallery test
# (tests/gallery) re-renders every entry with the built binary and fails when a committed picture
# no longer matches what the binary draws, so the README never shows an old picture.
set -euo pipefail
cd "$(dirname "$0")/.."
pelt=${PELT:-build/pelt}
out=docs/gallery
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if ! command -v convert >/dev/null || ! convert -version 2>/dev/null | grep -q ImageMagick; then
  echo "gallery: ImageMagick's convert is needed for the strips (apt-get install imagemagick fonts-dejavu-core)" >&2
  exit 1
fi

# The labels' font: DejaVu Sans (Debian's fonts-dejavu-core), given by file so ImageMagick needs
# no font configuration of its own.
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
[ -f "$font" ] || { echo "gallery: $font not found (apt-get install fonts-dejavu-core)" >&2; exit 1; }

manifest="$tmp/manifest.tsv"
printf '# made by scripts/gallery.sh: FILE\tX\tY\tW\tH\tARGS of `pelt render` that draw that region of FILE\n' >"$manifest"

# record FILE X Y W H ARG...: one manifest line, the arguments single-quoted for a shell.
record() {
  local file=$1 x=$2 y=$3 w=$4 h=$5
  shift 5
  local quoted=() a q="'"
  for a in "$@"; do quoted+=("$q${a//$q/$q\\$q$q}$q"); done
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$file" "$x" "$y" "$w" "$h" "${quoted[*]}" >>"$manifest"
}

# png_size FILE: "W H" from the PNG header.
png_size() {
  od -An -tu1 -j16 -N8 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'
}

for scene in examples/*.json; do
  name=$(basename "$scene" .json)
  "$pelt" render "$scene" -o "$out/$name.png" -q
  read -r w h < <(png_size "$out/$name.png")
  record "$name.png" 0 0 "$w" "$h" "$scene"
done

# strip NAME LABEL1 "SETS1" LABEL2 "SETS2" ...: the default scene (or $scene) rendered with each
# set of overrides at 384x384, side by side, each labelled below.
strip() {
  local name=$1
  shift
  local files=() i=0 base="${scene:-examples/bunny_fur.json}"
  while [ $# -gt 0 ]; do
    local label=$1 sets=$2
    shift 2
    local args=("$base" --width 384 --height 384)
    for s in $sets; do args+=(--set "$s"); done
    "$pelt" render "${args[@]}" -o "$tmp/$name-$i.png" -q
    record "$name.png" $((i * 384)) 0 384 384 "${args[@]}"
    convert "$tmp/$name-$i.png" -font "$font" -gravity south -background '#222' -fill white -pointsize 16 -splice 0x24 \
      -annotate +0+4 "$label" "$tmp/$name-$i-l.png"
    files+=("$tmp/$name-$i-l.png")
    i=$((i + 1))
  done
  convert "${files[@]}" +append "$out/$name.png"
}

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

cp "$manifest" "$out/manifest.tsv"
echo "gallery: wrote $out/ ($(($(wc -l <"$out/manifest.tsv") - 1)) pictures and panels in manifest.tsv)"
