#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every CTest test
# (GoogleTest programs, Python tests, browser tests).
#
#   scripts/test.sh                      the suite (what .ci/run calls)
#   scripts/test.sh --sanitize [ARGS]    the suite built with AddressSanitizer and
#                                        UndefinedBehaviorSanitizer in build-sanitize/;
#                                        ARGS go to ctest (e.g. -R 'binvox|vdb')
#
# The sanitizer build excludes what cannot run under ASan: the Python module
# (CPython is not instrumented; KCGMM_BUILD_PYTHON=OFF), the browser and
# three.js tests (node runs the instrumented kcgmm; they check rendering, not
# memory: -E '_browser_|_three_|export_node'), and the benchmarks. Leak checking
# stays on (ASan's default); scripts/sanitize.supp lists the third-party
# one-time allocations suppressed, each with its reason. Any report fails the
# test (halt_on_error, -fno-sanitize-recover).
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--sanitize" ]]; then
  shift
  if [ "$(id -u)" = 0 ]; then bash scripts/install-deps.sh; fi
  flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
  # The build type's own flags are replaced: RelWithDebInfo would append -O2
  # (overriding -O1) and -DNDEBUG; without NDEBUG, Eigen's and the library's
  # asserts (index bounds, sizes) stay on, which is what a sanitizer run wants.
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKCGMM_BUILD_PYTHON=OFF -DKCGMM_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="" -DCMAKE_C_FLAGS_RELWITHDEBINFO="" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined"
  # With -R REGEX only the test programs it names are built (and the CLI for the
  # CLI tests), so a subset is quick; without it, everything.
  targets=()
  for ((i = 1; i <= $#; i++)); do
    if [[ "${!i}" == "-R" ]]; then
      j=$((i + 1))
      for t in $(find src -name "*_test.cpp" | xargs -n1 basename | sed 's/\.cpp$//') fuzz_regression_test; do
        if grep -qE -- "${!j}" <<<"$t"; then targets+=("$t"); fi
      done
      targets+=(kcgmm-cli)
    fi
  done
  cmake --build build-sanitize -j"$(nproc 2>/dev/null || echo 2)" ${targets[@]+--target "${targets[@]}"}
  export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp:print_suppressions=0"
  ctest --test-dir build-sanitize --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" \
    -E '_browser_|_three_|export_node|python_' "$@"
  exit
fi
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)"
