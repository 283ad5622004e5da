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
printf '# made by scripts/gallery.sh: FILE\tX\tY\tW\tH\tARGS of `pelt render` that draw that region of FILE[\tCX,CY,CW,CH,S: the crop of that render, enlarged S x]\n' >"$manifest"

# record FILE X Y W H ARG...: one manifest line, the arguments single-quoted for a shell; with
# CROP=CX,CY,CW,CH,S set, that region of the render enlarged S times is what the region shows.
record() {
  local file=$1 x=$2 y=$3 w=$4 h=$5
  shift 5
  local quoted=() a q="'"
  for a in "$@"; do quoted+=("$q${a//$q/$q\\$q$q}$q"); done
  if [ -n "${CROP:-}" ]; then
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$file" "$x" "$y" "$w" "$h" "${quoted[*]}" "$CROP" >>"$manifest"
  else
    printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$file" "$x" "$y" "$w" "$h" "${quoted[*]}" >>"$manifest"
  fi
}

# png_size FILE: "W H" from the PNG header.
png_size() {
  od -An -tu1 -j16 -N8 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'
}

# (Not $scene: strip() below reads that as its scene, the default one when unset.)
for example in examples/*.json; do
  name=$(basename "$example" .json)
  "$pelt" render "$example" -o "$out/$name.png" -q
  read -r w h < <(png_size "$out/$name.png")
  record "$name.png" 0 0 "$w" "$h" "$example"
done

# label IN LABEL OUT: IN with LABEL on a dark band below it.
label() {
  convert "$1" -font "$font" -gravity south -background '#222' -fill white -pointsize 16 -splice 0x24 \
    -annotate +0+4 "$2" "$3"
}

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
    label "$tmp/$name-$i.png" "$label" "$tmp/$name-$i-l.png"
    files+=("$tmp/$name-$i-l.png")
    i=$((i + 1))
  done
  convert "${files[@]}" +append -define png:exclude-chunk=date,time "$out/$name.png"
}

strip thresholds "1 threshold (0.5)" "pattern.thresholds=[0.5] pattern.threshold_jitter=0" \
  "3 thresholds averaged (paper)" "pattern.thresholds=[0.4,0.5,0.6] pattern.threshold_jitter=0" \
  "and jittered (default)" "pattern.thresholds=[0.4,0.5,0.6] pattern.threshold_jitter=0.3"
strip selection "nearest view (paper)" "unit.select=nearest camera.azimuth_deg=35" \
  "blended views" "unit.select=blend camera.azimuth_deg=35"
strip prepass "no depth prepass" "micropolygons.depth_prepass=false" "depth prepass (default)" "micropolygons.depth_prepass=true"
strip culling "back-facing points drawn" "micropolygons.cull_backfacing=false camera.elevation_deg=40" \
  "culled at the silhouette" "micropolygons.cull_margin_deg=0 camera.elevation_deg=40" \
  "culled 30° past it (default)" "micropolygons.cull_backfacing=true camera.elevation_deg=40"
strip anchor "centred quads, inset prepass (paper)" "micropolygons.anchor=center micropolygons.prepass_inset=0.5" \
  "root on the point (default)" "micropolygons.anchor=base"
strip normalize "unit gray as stored (paper)" "unit.normalize=none" "mean-1 modulation (default)" "unit.normalize=view"
strip local_mean "pattern as drawn" "pattern.local_mean=0" "over its local mean (default)" "pattern.local_mean=0.25" \
  "sparser pattern, as drawn" "pattern.local_mean=0 pattern.thresholds=[0.5,0.6,0.7] pattern.body_gray=0.3" \
  "sparser, over its local mean" "pattern.local_mean=0.25 pattern.thresholds=[0.5,0.6,0.7] pattern.body_gray=0.3"
strip sampling "random points" "sampling.method=random" "blue-noise points (default)" "sampling.method=blue_noise"
strip composite "per pixel" "composite=per_pixel" "per image" "composite=per_image btf.offset=0"
scene=examples/fig6_btf.json strip shading "BTF per pixel" "btf.shading_rate=1" \
  "2x2 blocks" "btf.shading_rate=2" "8-pixel lattice (default)" "btf.shading_rate=8"
strip shadows "no shadow maps" "shadows.enabled=false camera.azimuth_deg=-60" \
  "shadows of the body" "shadows.enabled=true shadows.fur=false camera.azimuth_deg=-60" \
  "and of the fur (default)" "shadows.enabled=true shadows.fur=true camera.azimuth_deg=-60"
strip data "synthetic unit and BTF" "unit.path=data/units/fur btf.path=data/btf/fur.pbtf camera.azimuth_deg=-60" \
  "acquired with Cycles (default)" "camera.azimuth_deg=-60"
strip curved "flat BTF, no bounce" "btf.curved_horizon=false bounce.enabled=false camera.azimuth_deg=150" \
  "bounce off the body" "btf.curved_horizon=false camera.azimuth_deg=150" \
  "and the curved horizon (default)" "btf.curved_horizon=true camera.azimuth_deg=150"
strip elevation "elevation 10°" "tilt.elevation_deg=10" "30° (paper)" "tilt.elevation_deg=30" "60°" "tilt.elevation_deg=60"

# fidelity_NAME.png: pelt | the Cycles reference | the difference (pelt compare --diff), for every
# committed reference (data/references/NAME.png of tools/reference/scenes/NAME.json).
for ref in data/references/*.png; do
  name=$(basename "$ref" .png)
  case "$name" in *_bare | *_seed2) continue ;; esac
  scene=tools/reference/scenes/$name.json
  [ -f "$scene" ] || continue
  "$pelt" render "$scene" -o "$tmp/f-pelt.png" -q
  read -r w h < <(png_size "$tmp/f-pelt.png")
  record "fidelity_$name.png" 0 0 "$w" "$h" "$scene"
  "$pelt" compare "$tmp/f-pelt.png" "$ref" --body "data/references/${name}_bare.png" --diff "$tmp/f-diff.png" -q >/dev/null
  label "$tmp/f-pelt.png" "pelt" "$tmp/f-1.png"
  label "$ref" "Cycles reference" "$tmp/f-2.png"
  label "$tmp/f-diff.png" "difference x4 (orange: pelt brighter)" "$tmp/f-3.png"
  convert "$tmp/f-1.png" "$tmp/f-2.png" "$tmp/f-3.png" +append -define png:exclude-chunk=date,time "$out/fidelity_$name.png"
  # Up close: a 128 x 128 crop across the silhouette (the rightmost covered column of the
  # reference, at the height of the covered area's middle), each pixel shown 3 x 3, so strand
  # structure, fuzz and fringes are seen at the pixel scale. The Cycles references exist at the
  # default distance only, so "close" is the same renders enlarged, not a closer camera.
  read -r bw bh bx by < <(convert "$ref" -alpha extract -threshold 50% -format "%@\n" info: | tr 'x+' '  ')
  cx=$((bx + bw - 88)) cy=$((by + bh / 2 - 64))
  cx=$((cx < 0 ? 0 : cx > w - 128 ? w - 128 : cx)) cy=$((cy < 0 ? 0 : cy > h - 128 ? h - 128 : cy))
  k=1
  for f in "$tmp/f-pelt.png" "$ref" "$tmp/f-diff.png"; do
    convert "$f" -crop "128x128+$cx+$cy" +repage -scale 300% "$tmp/c-$k.png"
    k=$((k + 1))
  done
  CROP="$cx,$cy,128,128,3" record "fidelity_${name}_close.png" 0 0 384 384 "$scene"
  label "$tmp/c-1.png" "pelt, up close" "$tmp/c-1l.png"
  label "$tmp/c-2.png" "Cycles, up close" "$tmp/c-2l.png"
  label "$tmp/c-3.png" "difference x4" "$tmp/c-3l.png"
  convert "$tmp/c-1l.png" "$tmp/c-2l.png" "$tmp/c-3l.png" +append -define png:exclude-chunk=date,time "$out/fidelity_${name}_close.png"
done

cp "$manifest" "$out/manifest.tsv"
echo "gallery: wrote $out/ ($(($(wc -l <"$out/manifest.tsv") - 1)) pictures and panels in manifest.tsv)"
