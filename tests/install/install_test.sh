#!/usr/bin/env bash
# install_test.sh BUILD_DIR CONSUMER_DIR CMAKE: the CTest test install.prefix_consumer.
#   1. installs BUILD_DIR (already built: nothing is rebuilt) into a temporary prefix, then moves
#      the prefix, so nothing may point back to the first place or to the checkout;
#   2. runs the moved PREFIX/bin/pelt render with no scene from another folder: it must find the
#      default scene (and its mesh, unit and BTF) under PREFIX/share/pelt;
#   3. builds CONSUMER_DIR (a CMake project: find_package(pelt CONFIG), pelt::pelt) against the
#      moved prefix and renders the installed example scene with it;
#   4. builds the same program with `pkg-config --cflags --libs pelt` and runs it;
#   5. imports the installed Python module (when built) and renders its default scene, which must
#      be the prefix's;
#   6. checks a consumer's error: a missing scene gives its message and exit status 2.
set -euo pipefail
build=$1 consumer=$2 cmake=${3:-cmake}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "install_test: FAILED: $*" >&2
  exit 1
}
is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

"$cmake" --install "$build" --prefix "$tmp/first" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
mv "$tmp/first" "$tmp/prefix"
p="$tmp/prefix"
for f in bin/pelt include/pelt/scene/scene.h share/pelt/examples/bunny_fur.json share/pelt/data/meshes/bunny.obj \
  share/pelt/data/units/fur/unit.json share/pelt/data/btf/fur.pbtf share/doc/pelt/README.md; do
  [ -e "$p/$f" ] || fail "the install has no $f"
done
ls "$p"/lib*/cmake/pelt/peltConfig.cmake >/dev/null || fail "the install has no lib/cmake/pelt/peltConfig.cmake"
pcdir="$(dirname "$(ls "$p"/lib*/pkgconfig/pelt.pc)")"

# 2. The moved binary, from a folder that is neither the prefix nor the checkout.
mkdir "$tmp/elsewhere"
(cd "$tmp/elsewhere" && "$p/bin/pelt" render -v --width 64 --height 64 --set sampling.count=3000 -o out.png) \
  >"$tmp/render.log" 2>&1 || { cat "$tmp/render.log"; fail "the moved pelt render"; }
is_png "$tmp/elsewhere/out.png" || fail "the moved pelt render wrote no PNG"
grep -q "$p/share/pelt/" "$tmp/render.log" || { cat "$tmp/render.log"; fail "pelt render did not read its data from $p/share/pelt"; }

# 3. A CMake consumer.
"$cmake" -S "$consumer" -B "$tmp/consumer-build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$p" \
  >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configuring the consumer"; }
"$cmake" --build "$tmp/consumer-build" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "building the consumer"; }
"$tmp/consumer-build/consumer" "$p/share/pelt/examples/bunny_fur.json" "$tmp/cmake.png" || fail "running the CMake consumer"
is_png "$tmp/cmake.png" || fail "the CMake consumer wrote no PNG"

# 4. The same program through pelt.pc.
export PKG_CONFIG_PATH="$pcdir${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
flags="$(pkg-config --cflags --libs pelt)" || fail "pkg-config --cflags --libs pelt"
# A shared pelt in a prefix off the loader's path is found through the program's run path.
libdir="$(pkg-config --variable=libdir pelt)"
# shellcheck disable=SC2086
"${CXX:-c++}" -std=c++20 -O1 "$consumer/main.cpp" -o "$tmp/consumer-pc" $flags -Wl,-rpath,"$libdir" ||
  fail "building with pkg-config"
"$tmp/consumer-pc" "$p/share/pelt/examples/towel_torus.json" "$tmp/pc.png" || fail "running the pkg-config consumer"
is_png "$tmp/pc.png" || fail "the pkg-config consumer wrote no PNG"

# 5. The installed Python module, when this build has one: its bundled data is the prefix's.
pydir="$(ls -d "$p"/lib/python3*/dist-packages 2>/dev/null | head -1)"
if [ -n "$pydir" ] && ls "$pydir"/pelt*.so >/dev/null 2>&1; then
  py=/usr/bin/python3
  [ -x "$py" ] || py=python3
  (cd "$tmp/elsewhere" && PYTHONPATH="$pydir" "$py" -c '
import sys, pelt
scene = pelt.default_scene()
assert str(scene).startswith(sys.argv[1]), scene
s = pelt.Scene()
s.set("sampling.count", 2000)
img = s.render(width=32, height=32)
assert img.shape == (32, 32, 4), img.shape
' "$p/share/pelt/") || fail "the installed Python module"
fi

# 6. Bad input through the library: the message, exit 2, no output.
set +e
"$tmp/consumer-build/consumer" "$tmp/missing.json" "$tmp/bad.png" 2>"$tmp/err.log"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "a missing scene gave exit status $rc, not 2"
grep -q "missing.json" "$tmp/err.log" || { cat "$tmp/err.log"; fail "a missing scene's message does not name the file"; }
[ ! -e "$tmp/bad.png" ] || fail "a failed consumer run left an output"
echo "install_test: ok (installed, moved, rendered with bin/pelt, the CMake consumer and the pkg-config consumer)"
