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

# The installed programs find the optional modules (src/io/module_loader.hpp)
# under this prefix, not the build tree's: the CLI writes a video, and the
# Python module hands a .vdb file to libopenvdb (a 16-byte file with the VDB
# magic and an old format version, which passes the header check and in which
# libopenvdb finds no grid).
grep -q "lib/kcgmm/libkcgmm_ffmpeg.so" "$work/install.log" || { echo "consumer_test: the FFmpeg module is not installed" >&2; exit 1; }
grep -q "lib/kcgmm/libkcgmm_openvdb.so" "$work/install.log" || { echo "consumer_test: the OpenVDB module is not installed" >&2; exit 1; }
LD_DEBUG=files "$work/prefix/bin/kcgmm" synth body --motion "$root/data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh" \
  --out "$work/synth" --video --count 2 -q 2> "$work/ld.log"
[ -s "$work/synth/video/C1.mp4" ] || { echo "consumer_test: the installed kcgmm wrote no video" >&2; exit 1; }
grep -q "file=$work/prefix/lib/kcgmm/libkcgmm_ffmpeg.so" "$work/ld.log" ||
  { echo "consumer_test: the installed kcgmm did not load the installed FFmpeg module:" >&2; grep kcgmm_ffmpeg "$work/ld.log" >&2; exit 1; }
python_dir=$(find "$work/prefix" -name 'kcgmm.cpython-*.so' -printf '%h\n' | head -1)
if [ -n "$python_dir" ]; then
  printf ' BDV\0\0\0\0d\0\0\0\0\0\0\0' > "$work/old.vdb"
  PYTHONPATH="$python_dir" LD_DEBUG=files /usr/bin/python3 - "$work/old.vdb" 2> "$work/ld-python.log" <<'PY'
import sys
import kcgmm
try:
    kcgmm.read_frame(sys.argv[1])
except kcgmm.InputError as e:
    if "no float, double or bool grid" not in str(e):
        sys.exit(f"consumer_test: the installed Python module: {e}")
else:
    sys.exit("consumer_test: a 16-byte .vdb file was read")
PY
  grep -q "file=$work/prefix/lib/kcgmm/libkcgmm_openvdb.so" "$work/ld-python.log" ||
    { echo "consumer_test: the installed Python module did not load the installed OpenVDB module" >&2; exit 1; }
fi
