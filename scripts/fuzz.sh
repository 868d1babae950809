#!/usr/bin/env bash
# Fuzzes every reader (fuzz/README.md) with libFuzzer + ASan + UBSan until each
# target has used SECONDS of CPU time in total (default 600, the 10 CPU-minutes
# per target of issue 12), and prints one line per target: executions,
# coverage (edges "cov" and features "ft" of its last run), CPU seconds, runs,
# corpus size, findings (reproduced: they fail again when run alone).
#
#   bash scripts/fuzz.sh [--minimal] [--jobs N] [--fresh] [SECONDS] [TARGET...]
#   e.g. nice -n 19 bash scripts/fuzz.sh --minimal --jobs 2 600
#
# CPU time, not wall time: under `nice -n 19` on a busy machine a target gets
# only idle CPU and its runs take longer on the clock. Totals accumulate across
# calls (build-fuzz/totals/<target>): a call continues the last; --fresh starts
# again. --jobs N fuzzes N targets at once (default 1).
#
# Default build: CMake in build-fuzz/ with clang 14 (scripts/install-deps.sh
# --fuzz), the whole library instrumented (an hour on a loaded machine).
# --minimal instead compiles straight with clang++ (through ccache when there)
# the folders of the readers' areas into one archive each, every source once,
# and links each target against them: the linker takes what the target needs.
# Same sanitizers, limits and report.
#
# Seeds: real files of data/ and models/, and frames of every format made from
# a synthetic hand frame (kcgmm synth, converted as docs/input-formats.md does),
# calibrations and manifests (scripts/fuzz_seeds.py). Limits: -rss_limit_mb=2048
# and -malloc_limit_mb=1024, so a memory bomb is a finding; -timeout=10 s per
# input. Findings land in build-fuzz/findings/<target>/; keep each as a
# regression test in fuzz/regressions/<target>/ (CTest's fuzz_regression_test
# replays them through the same target code).
set -euo pipefail
cd "$(dirname "$0")/.."
minimal=0 jobs=1 fresh=0
while [[ "${1:-}" == --* ]]; do
  case $1 in
    --minimal) minimal=1; shift ;;
    --jobs) jobs=$2; shift 2 ;;
    --fresh) fresh=1; shift ;;
    *) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(binvox npy ply xyz csv vdb bvh model cameras png poses toml easymocap manifest)
if [ "$(id -u)" = 0 ]; then bash scripts/install-deps.sh --fuzz; fi
B=build-fuzz
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
if (( minimal )); then
  # The library's sources as CMake takes them (kcgmm_add_concept: every .cpp
  # of a concept folder but its *_test.cpp), each folder compiled once into a
  # static archive $B/lib/libfuzz_<folder>.a (objects through ccache when
  # there); every target is linked against the archives, so the linker takes
  # only the objects its reader needs and no list can go stale when a source
  # is added. The folders: the readers' areas (core, vdb, carve) and batch
  # (the manifest reader).
  folders=(model io fit track eval mocap vdb carve batch)
  libs="-lyaml-cpp -lpng -ltomlplusplus -lopencv_imgproc -lopencv_core -fopenmp=libomp"
  defines="-DKCGMM_SOURCE_DIR='\"$PWD\"' -DKCGMM_INSTALL_MODEL_DIR='\"/usr/local/share/kcgmm/models\"'
           -DKCGMM_INSTALL_MODULE_DIR='\"/usr/local/lib/kcgmm\"' -DKCGMM_MODULE_DIR_FROM_BIN='\"../lib/kcgmm\"'"
  includes="-Iinclude -Isrc -I/usr/include/eigen3 -I/usr/include/opencv4"
  cc="clang++-14"; command -v ccache > /dev/null && cc="ccache clang++-14"
  mkdir -p $B/fuzz $B/obj $B/lib
  # Objects written under a temporary name and renamed; an archive rebuilt
  # when one of its objects is newer.
  build_folder() {
    local d=$1 s o objects=()
    rm -f $B/lib/fuzz_$d.ok
    for s in $(ls src/$d/*.cpp | grep -v '_test\.cpp$'); do
      o=$B/obj/$(tr / _ <<<"${s%.cpp}").o
      # Always recompiled through ccache (a hit when unchanged); without ccache
      # only when missing or older than its source or a header.
      if [[ $cc == ccache* || ! -f $o || -n $(find "$s" include src -newer "$o" -name '*.[ch]pp' -print -quit) ]]; then
        # shellcheck disable=SC2086
        eval $cc -std=c++20 $flags $defines $includes -c "$s" -o "$o.tmp" && mv -f "$o.tmp" "$o" || return 1
      fi
      objects+=("$o")
    done
    if [[ ! -f $B/lib/libfuzz_$d.a || -n $(find "${objects[@]}" -newer $B/lib/libfuzz_$d.a -print -quit) ]]; then
      rm -f $B/lib/libfuzz_$d.a.tmp && ar rcs $B/lib/libfuzz_$d.a.tmp "${objects[@]}" && mv -f $B/lib/libfuzz_$d.a.tmp $B/lib/libfuzz_$d.a || return 1
    fi
    touch $B/lib/fuzz_$d.ok
  }
  # The folders compiled side by side, one per core.
  cores=$(nproc 2>/dev/null || echo 2)
  for d in "${folders[@]}"; do
    build_folder "$d" > $B/build_folder_$d.log 2>&1 &
    while (( $(jobs -rp | wc -l) >= cores )); do wait -n || true; done
  done
  wait || true
  failed=0
  for d in "${folders[@]}"; do
    if [[ ! -f $B/lib/fuzz_$d.ok ]]; then
      echo "fuzz.sh: compiling src/$d failed: $B/build_folder_$d.log" >&2
      failed=1
    fi
  done
  (( failed == 0 )) || exit 1
  # The optional modules (src/io/module_loader.hpp), instrumented too, where a
  # target in $B/fuzz finds them ($B/fuzz/../lib/kcgmm): libopenvdb's reading
  # of a .vdb is what fuzz_vdb fuzzes.
  mkdir -p $B/lib/kcgmm
  build_module() {  # name sources... -- libraries...
    local name=$1 sources=() o objects=()
    shift
    while [[ $1 != -- ]]; do sources+=("$1"); shift; done
    shift
    for s in "${sources[@]}"; do
      o=$B/obj/$(tr / _ <<<"${s%.cpp}").o
      # shellcheck disable=SC2086
      eval $cc -std=c++20 -fPIC $flags $defines $includes -c "$s" -o "$o.tmp" && mv -f "$o.tmp" "$o" || return 1
      objects+=("$o")
    done
    clang++-14 -shared -fsanitize=address,undefined "${objects[@]}" "$@" -o $B/lib/kcgmm/lib$name.so.tmp &&
      mv -f $B/lib/kcgmm/lib$name.so.tmp $B/lib/kcgmm/lib$name.so
  }
  build_module kcgmm_openvdb src/vdb/openvdb/*.cpp -- -lopenvdb -ltbb -lImath-3_1 ||
    { echo "fuzz.sh: building the OpenVDB module failed" >&2; exit 1; }
  build_module kcgmm_ffmpeg src/carve/ffmpeg/*.cpp -- -lavformat -lavcodec -lavutil -lswscale ||
    { echo "fuzz.sh: building the FFmpeg module failed" >&2; exit 1; }
  archives="-Wl,--start-group $(printf "$B/lib/libfuzz_%s.a " "${folders[@]}") -Wl,--end-group"
  # One target, built inside its fuzzing job (so one target's link overlaps
  # another's fuzzing).
  build_one() {
    local t=$1 main ext
    main=fuzz/fuzz_$t.cpp ext=""
    if [ ! -f "$main" ]; then main=fuzz/frame_target.cpp ext="-DKCGMM_FUZZ_EXTENSION='\".$t\"'"; fi
    # shellcheck disable=SC2086
    eval $cc -std=c++20 $flags $ext $includes -c "$main" -o $B/obj/fuzz_$t.o || return 1
    # shellcheck disable=SC2086
    clang++-14 -fsanitize=fuzzer,address,undefined $B/obj/fuzz_$t.o $archives $libs -o $B/fuzz/fuzz_$t
  }
else
  cmake -S . -B $B -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DKCGMM_FUZZ=ON -DKCGMM_BUILD_TESTS=OFF -DKCGMM_BUILD_PYTHON=OFF -DKCGMM_BUILD_BENCH=OFF -DKCGMM_BUILD_REPORT=OFF \
    -DCMAKE_CXX_FLAGS="$flags" > $B.configure.log
  cmake --build $B -j"$(nproc 2>/dev/null || echo 2)" --target $(printf 'fuzz_%s ' "${targets[@]}")
fi

# --- seed corpora, made in $B/seeds.new and renamed when complete (a run that
# stopped half-way must not leave a seeds folder that the next run trusts)
seeds=$B/seeds
if [ ! -d $seeds ]; then
  K=build/bin/kcgmm
  [ -x $K ] || { echo "fuzz.sh: needs the normal build's $K for the seed frames (bash scripts/build.sh)" >&2; exit 1; }
  final=$seeds
  seeds=$B/seeds.new
  rm -rf $seeds
  mkdir -p $seeds
  $K synth hand --out $seeds/hand --count 2 --voxel-size 0.008 -q
  /usr/bin/python3 scripts/fuzz_seeds.py $seeds/hand/frames/000000.binvox data/capture-sample/cameras.json $seeds
  cp data/real-footage/*.toml $seeds/toml/
  mkdir -p $seeds/binvox $seeds/bvh $seeds/model $seeds/cameras $seeds/png $seeds/poses
  cp $seeds/hand/frames/*.binvox $seeds/binvox/
  cp data/mocap/*/*.bvh $seeds/bvh/ 2>/dev/null || true
  # The first few of a sorted list, read through process substitution: with
  # pipefail, `find | head` fails when head closes the pipe on a find that has
  # more to write (SIGPIPE, status 141), which ended this script here.
  mapfile -t few < <(find data -name '*.bvh' -size -200k | sort | head -8)
  for f in "${few[@]}"; do cp "$f" $seeds/bvh/; done
  cp models/*.yaml $seeds/model/
  find data -name 'cameras.json' -exec sh -c 'cp "$1" "'$seeds'/cameras/$(echo "$1" | tr / _)"' _ {} \;
  mapfile -t few < <(find data -name '*.png' -size -64k | sort | head -12)
  for f in "${few[@]}"; do cp "$f" "$seeds/png/$(echo "$f" | tr / _)"; done
  head -c 200000 data/capture-sample/truth.jsonl > $seeds/poses/truth-head.jsonl
  cp $seeds/hand/truth.jsonl $seeds/poses/hand-truth.jsonl
  cp $seeds/hand/init.json data/capture-sample/init_joints.json $seeds/poses/
  mv $seeds $final
  seeds=$final
fi

if (( fresh )); then
  for t in "${targets[@]}"; do rm -rf $B/corpus/$t $B/findings/$t $B/totals/$t; done
fi
mkdir -p $B/corpus $B/findings
# One target: libFuzzer runs on its corpus, each for the CPU time still missing
# (at least 30 s, at most 120 s, so progress is saved often; wall time >= CPU
# time, so a run never overshoots by much; under `nice` or on a loaded machine
# it takes longer on the clock), until the target's total reaches SECONDS of
# CPU (user + sys of the fuzzer and the children it forks, /usr/bin/time).
# Totals (CPU s, executions, runs, last cov and ft) accumulate across calls in
# $B/totals/<target>: a second call continues where the first stopped, and
# `--fresh` starts again (corpora, findings and totals removed).
fuzz_one() {
  local t=$1 log=$B/fuzz_$1.log cpu=0 execs=0 runs=0 cov='?' ft='?'
  if (( minimal )); then
    build_one "$t" > $B/build_$t.log 2>&1 || { echo "fuzz.sh: building fuzz_$t failed: $B/build_$t.log" >&2; return 1; }
  fi
  mkdir -p $B/corpus/$t $B/findings/$t $B/totals
  [ -f $B/totals/$t ] && read -r cpu execs runs cov ft < $B/totals/$t
  : > "$log"
  # The targets' scratch files (fuzz_input.hpp) in a folder of the target's own, removed at the end.
  local tmp=$PWD/$B/tmp/$t
  mkdir -p "$tmp"
  while (( cpu < seconds )); do
    local chunk=$((seconds - cpu)) run_cpu last
    (( chunk < 30 )) && chunk=30
    (( chunk > 120 )) && chunk=120
    TMPDIR=$tmp ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
    LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp" \
      /usr/bin/time -f 'cpu_seconds %U %S' -o "$log.time" \
      $B/fuzz/fuzz_$t $B/corpus/$t $seeds/$t -max_total_time=$chunk -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -timeout=10 -max_len=1048576 -artifact_prefix=$B/findings/$t/ -print_final_stats=1 > "$log.run" 2>&1 || true
    cat "$log.run" >> "$log"
    run_cpu=$(awk '/^cpu_seconds/ {printf "%d", $2 + $3 + 0.5}' "$log.time")
    runs=$((runs + 1))
    cpu=$((cpu + run_cpu))
    # The fuzzer's own final statistics are the run's last (the VDB reader's
    # forked child may print some before).
    execs=$((execs + $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log.run" | tail -1 | grep -o '[0-9]*$' || echo 0)))
    last=$(grep -E '^#[0-9]+' "$log.run" | tail -1 || true)
    if [[ $last == *cov:* ]]; then
      cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*')
      ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*')
    fi
    echo "$cpu $execs $runs $cov $ft" > $B/totals/$t
    # A run that stopped on a finding restarts (the finding is kept); one that
    # stopped at once for another reason would loop: give up.
    if ! grep -q 'stat::number_of_executed_units' "$log.run" && (( run_cpu < 2 )); then
      echo "fuzz.sh: fuzz_$t stopped at once: $log" >&2
      break
    fi
  done
  rm -f "$log.time" "$log.run"
  # A finding counts when it reproduces: run alone, the input fails again. One
  # that does not (an oom- artifact of the VDB reader's forked child, which
  # inherits libFuzzer's malloc hook: frame_target.cpp; a timeout of a loaded
  # machine) goes to not-reproduced/.
  local a scratch
  scratch=$(mktemp -d)
  for a in $B/findings/$t/*-*; do
    [ -f "$a" ] || continue
    if TMPDIR=$tmp ASAN_OPTIONS="detect_leaks=1" LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp" \
        $B/fuzz/fuzz_$t "$a" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
        -artifact_prefix="$scratch/" > /dev/null 2>&1; then
      mkdir -p $B/findings/$t/not-reproduced && mv "$a" $B/findings/$t/not-reproduced/
    fi
  done
  rm -rf "$scratch" "$tmp"
  local corpus findings
  corpus=$(ls $B/corpus/$t | wc -l)
  findings=$(find $B/findings/$t -maxdepth 1 -type f | wc -l)
  printf '%-10s %10s %7s %7s %8s %5s %7s %s\n' "$t" "$execs" "$cov" "$ft" "$cpu" "$runs" "$corpus" "$findings" > $B/fuzz_$t.summary
  cat $B/fuzz_$t.summary
}

printf '%-10s %10s %7s %7s %8s %5s %7s %s\n' target execs cov ft cpu_s runs corpus findings
running=0
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  running=$((running + 1))
  if (( running >= jobs )); then wait -n || true; running=$((running - 1)); fi
done
wait
echo "logs: $B/fuzz_<target>.log; findings: $B/findings/<target>/ (crash-*, leak-*, oom-*, timeout-*, slow-unit-*)"
