#!/usr/bin/env bash
# Fuzzes every reader (fuzz/README.md) with libFuzzer + ASan + UBSan for SECONDS
# seconds each (default 600, the 10 CPU-minutes per target of issue 12), one
# target after another, and prints one line per target: executions, coverage
# (edges "cov" and features "ft"), corpus size, findings.
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. bash scripts/fuzz.sh 60 binvox vdb
#
# Builds in build-fuzz/ with clang 14 (scripts/install-deps.sh --fuzz).
# Seeds: real files of data/ and models/, and frames of every format made from
# a synthetic hand frame (kcgmm synth, converted as docs/input-formats.md does).
# Limits: -rss_limit_mb=2048 and -malloc_limit_mb=1024, so a memory bomb is a
# finding; -timeout=10 s per input. Findings land in build-fuzz/findings/<target>/;
# keep each as a regression test (fuzz/regressions/<target>/, run by CTest's
# fuzz_regression_test).
#
#   bash scripts/fuzz.sh --minimal SECONDS TARGET...
#
# builds each target from only the library sources it needs (listed below;
# binvox and bvh), straight with clang++, no CMake: minutes instead of an hour
# on a loaded machine. Same sanitizers, limits and report.
set -euo pipefail
cd "$(dirname "$0")/.."
minimal=0
if [[ "${1:-}" == "--minimal" ]]; then minimal=1; shift; fi
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(binvox npy ply xyz csv vdb bvh model cameras png poses)
if [ "$(id -u)" = 0 ]; then bash scripts/install-deps.sh --fuzz; fi
B=build-fuzz
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
if (( minimal )); then
  declare -A sources=(
    [binvox]="src/io/binvox.cpp src/io/file_util.cpp src/io/points.cpp"
    [bvh]="src/mocap/bvh_reader.cpp src/mocap/bvh_kinematics.cpp src/mocap/bvh_skeleton.cpp src/io/file_util.cpp src/model/rotation.cpp"
  )
  mkdir -p $B/fuzz
  for t in "${targets[@]}"; do
    [[ -n "${sources[$t]:-}" ]] || { echo "fuzz.sh --minimal: no source list for $t (binvox, bvh)" >&2; exit 1; }
    # shellcheck disable=SC2086
    clang++-14 -std=c++20 $flags -fsanitize=fuzzer -Iinclude -Isrc -I/usr/include/eigen3 \
      fuzz/fuzz_$t.cpp ${sources[$t]} -o $B/fuzz/fuzz_$t
  done
else
  cmake -S . -B $B -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DKCGMM_FUZZ=ON -DKCGMM_BUILD_TESTS=OFF -DKCGMM_BUILD_PYTHON=OFF -DKCGMM_BUILD_BENCH=OFF -DKCGMM_BUILD_REPORT=OFF \
    -DCMAKE_CXX_FLAGS="$flags" > $B.configure.log
  cmake --build $B -j"$(nproc 2>/dev/null || echo 2)" --target $(printf 'fuzz_%s ' "${targets[@]}")
fi

# --- seed corpora
seeds=$B/seeds
if [ ! -d $seeds ]; then
  mkdir -p $seeds
  K=build/bin/kcgmm
  [ -x $K ] || { echo "fuzz.sh: needs the normal build's $K for the seed frames (bash scripts/build.sh)" >&2; exit 1; }
  $K synth hand --out $seeds/hand --frames 2 --voxel 0.008 -q
  /usr/bin/python3 scripts/fuzz_seeds.py $seeds/hand/frames/000000.binvox $seeds
  mkdir -p $seeds/binvox $seeds/bvh $seeds/model $seeds/cameras $seeds/png $seeds/poses
  cp $seeds/hand/frames/*.binvox $seeds/binvox/
  cp data/mocap/*/*.bvh $seeds/bvh/ 2>/dev/null || true
  find data -name '*.bvh' -size -200k | head -8 | xargs -I{} cp {} $seeds/bvh/
  cp models/*.yaml $seeds/model/
  find data -name 'cameras.json' -exec sh -c 'cp "$1" "'$seeds'/cameras/$(echo "$1" | tr / _)"' _ {} \;
  find data -name '*.png' -size -64k | head -12 | while read -r f; do cp "$f" "$seeds/png/$(echo "$f" | tr / _)"; done
  head -c 200000 data/capture-sample/truth.jsonl > $seeds/poses/truth-head.jsonl
  cp $seeds/hand/truth.jsonl $seeds/poses/hand-truth.jsonl
  cp $seeds/hand/init.json data/capture-sample/init_joints.json $seeds/poses/
fi

mkdir -p $B/corpus $B/findings
printf '%-8s %10s %8s %8s %7s %s\n' target execs cov ft corpus findings
for t in "${targets[@]}"; do
  mkdir -p $B/corpus/$t $B/findings/$t
  log=$B/fuzz_$t.log
  ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
  LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp" \
    $B/fuzz/fuzz_$t $B/corpus/$t $seeds/$t -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -timeout=10 -max_len=1048576 -artifact_prefix=$B/findings/$t/ -print_final_stats=1 > "$log" 2>&1 || true
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo ?)
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo ?)
  corpus=$(ls $B/corpus/$t | wc -l)
  findings=$(ls $B/findings/$t | wc -l)
  printf '%-8s %10s %8s %8s %7s %s\n' "$t" "$execs" "$cov" "$ft" "$corpus" "$findings"
done
echo "logs: $B/fuzz_<target>.log; findings: $B/findings/<target>/ (crash-*, leak-*, oom-*, timeout-*)"
