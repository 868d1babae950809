#!/usr/bin/env bash
# The consumer-project test (issue 10): install the built library into a
# temporary prefix, configure tests/consumer as an outside project with
# find_package(kcgmm), link it against kcgmm::core alone, check that its link
# line names none of the other areas' libraries (OpenCV, OpenVDB, FFmpeg,
# libpng, libjpeg, tinygltf, toml++), and run it.
#
#   bash tests/consumer/consumer_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
# The consumer is compiled and linked as the library was (a library built with
# ASan+UBSan, scripts/test.sh --sanitize, needs their runtime in the program).
cxx_flags=$(sed -n 's/^CMAKE_CXX_FLAGS:STRING=//p' "$build/CMakeCache.txt")
link_flags=$(sed -n 's/^CMAKE_EXE_LINKER_FLAGS:STRING=//p' "$build/CMakeCache.txt")
cmake -S "$here" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$cxx_flags" -DCMAKE_EXE_LINKER_FLAGS="$link_flags" > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
link=$(cat "$work"/build/CMakeFiles/consumer.dir/link.txt)
for lib in opencv openvdb avformat avcodec swscale libpng jpeg tinygltf tomlplusplus kcgmm_carve kcgmm_vdb kcgmm_report; do
  if grep -qi -- "$lib" <<<"$link"; then
    echo "consumer_test: the consumer of kcgmm::core links $lib:" >&2
    echo "$link" >&2
    exit 1
  fi
done
grep -q "libkcgmm_core.a" <<<"$link" || { echo "consumer_test: libkcgmm_core.a is not on the link line: $link" >&2; exit 1; }
"$work/build/consumer" "$root/models/hand.yaml"
