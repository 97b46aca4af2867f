#!/usr/bin/env bash
# install.consumer: cmake --install into a temporary prefix, then use that install the ways the
# README says: a CMake project (find_package + peduncle::core), pkg-config, the installed CLI,
# data and Python module. Arguments: CMAKE BUILD_DIR CONSUMER_SOURCE WORK_DIR [PYTHON].
set -euo pipefail
cmake_bin=$1 build=$2 consumer_src=$3 work=$4 python=${5:-}
fail() { echo "install.consumer: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
"$cmake_bin" --install "$build" --prefix "$prefix" > "$work/install.log"

# What the install holds.
for f in bin/peduncle bin/peduncle-studio; do [ -x "$prefix/$f" ] || fail "$f is missing"; done
libdir=$(cd "$prefix" && dirname "$(find . -name libpeduncle_core.a | head -1)")
[ "$libdir" != "." ] || fail "libpeduncle_core.a is missing"
for f in "$libdir/libpeduncle_plot.a" "$libdir/pkgconfig/peduncle-core.pc" \
         "$libdir/cmake/PeduncleStudio/PeduncleStudioConfig.cmake" \
         "$libdir/cmake/PeduncleStudio/PeduncleStudioConfigVersion.cmake" \
         include/peduncle/core/detector/Detector.h include/peduncle/plot/PrChart.h \
         share/peduncle-studio/labels.json share/peduncle-studio/sample/manifest.json \
         share/applications/peduncle-studio.desktop \
         share/icons/hicolor/scalable/apps/peduncle-studio.svg \
         share/man/man1/peduncle.1 share/man/man1/peduncle-studio.1; do
  [ -f "$prefix/$f" ] || fail "$f is missing"
done
# No path of the build or source tree in what a consumer reads.
src=$(cd "$consumer_src/../../.." && pwd)
if grep -rlF -e "$build" -e "$src" "$prefix/$libdir/cmake" "$prefix/$libdir/pkgconfig"; then
  fail "the package refers to the build or source tree (files above)"
fi

# A model from the installed command line, on the installed sample.
sample="$prefix/share/peduncle-studio/sample"
"$prefix/bin/peduncle" --version
"$prefix/bin/peduncle" train --max-samples 3000 --out "$work/sample.model" \
  "$sample/sample_01_red.ply" "$sample/sample_03_green.ply" --json > "$work/train.json"
"$prefix/bin/peduncle" evaluate --model "$work/sample.model" --json "$sample/sample_02_red.ply" \
  > "$work/expected.json"

same_summary() {  # expected.json and a consumer's output agree on every number they share
  "${python:-python3}" - "$work/expected.json" "$1" <<'PY'
import json, sys
want, got = (json.load(open(p)) for p in sys.argv[1:3])
for key in ("auc_pr", "average_precision", "points", "positives"):
    if abs(want[key] - got[key]) > 1e-12:
        sys.exit(f"{key}: consumer {got[key]}, peduncle evaluate {want[key]}")
print("consumer agrees with peduncle evaluate:", got)
PY
}

# 1. CMake: configure, build and run the consumer project against the install.
"$cmake_bin" -S "$consumer_src" -B "$work/cmake-consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/cmake-consumer.log" \
  || { cat "$work/cmake-consumer.log" >&2; fail "configuring the consumer failed"; }
"$cmake_bin" --build "$work/cmake-consumer" -j2 > "$work/cmake-build.log" \
  || { cat "$work/cmake-build.log" >&2; fail "building the consumer failed"; }
"$work/cmake-consumer/consumer" "$work/sample.model" "$sample/sample_02_red.ply" \
  > "$work/cmake-consumer.json"
same_summary "$work/cmake-consumer.json"

# 2. pkg-config: the same program built with the flags of peduncle-core.pc.
export PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig"
pkg-config --exists --print-errors peduncle-core
[ "$(pkg-config --modversion peduncle-core)" = "$("$prefix/bin/peduncle" --version | awk '{print $2}')" ] \
  || fail "pkg-config's version differs from peduncle --version"
# shellcheck disable=SC2046
c++ -std=c++17 -O1 "$consumer_src/main.cpp" -o "$work/pc-consumer" \
  $(pkg-config --cflags --libs peduncle-core) || fail "building with pkg-config failed"
"$work/pc-consumer" "$work/sample.model" "$sample/sample_02_red.ply" > "$work/pc-consumer.json"
same_summary "$work/pc-consumer.json"

# 3. Python: the module installed into the prefix imports from there and reads the sample.
if [ -n "$python" ]; then
  site=$(cd "$prefix" && ls -d lib/python3*/dist-packages 2>/dev/null | head -1)
  [ -n "$site" ] && [ -f "$prefix/$site/peduncle/__init__.py" ] || fail "the Python module is missing"
  PYTHONPATH="$prefix/$site" "$python" - "$prefix" "$sample" <<'PY'
import sys, peduncle
prefix, sample = sys.argv[1:3]
assert peduncle.__file__.startswith(prefix), peduncle.__file__
cloud = peduncle.read_cloud(sample + "/sample_02_red.ply")
print("python: installed module", peduncle.__version__, "read", len(cloud), "points")
PY
fi
echo "install.consumer: ok"
