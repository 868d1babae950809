#!/usr/bin/env bash
# The fixed cost of starting kcgmm (issue 14: on a short clip the start-up, not
# the tracking, set the process's rate): wall time of `kcgmm --version`, and the
# shared libraries the program maps at start (FFmpeg and OpenVDB are modules
# opened on first use, src/io/module_loader.hpp: they are not among them).
#
#   bash scripts/startup-time.sh [--runs 50] [KCGMM]     (default build/bin/kcgmm)
#   e.g. bash scripts/startup-time.sh --runs 50 /work/old/build/bin/kcgmm
#
# Prints the median and the minimum over RUNS starts (after 3 untimed ones)
# and the count of shared libraries `ldd` lists.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=50
if [[ "${1:-}" == "--runs" ]]; then runs=$2; shift 2; fi
K=${1:-build/bin/kcgmm}
[ -x "$K" ] || { echo "startup-time.sh: no program $K (bash scripts/build.sh)" >&2; exit 1; }
/usr/bin/python3 - "$K" "$runs" <<'PY'
import statistics, subprocess, sys, time
k, runs = sys.argv[1], int(sys.argv[2])
for _ in range(3):
    subprocess.run([k, "--version"], stdout=subprocess.DEVNULL, check=True)
times = []
for _ in range(runs):
    t = time.perf_counter()
    subprocess.run([k, "--version"], stdout=subprocess.DEVNULL, check=True)
    times.append(1000 * (time.perf_counter() - t))
libs = [l for l in subprocess.run(["ldd", k], capture_output=True, text=True, check=True).stdout.splitlines() if "=>" in l or "ld-linux" in l]
print(f"{k}: `kcgmm --version` median {statistics.median(times):.1f} ms, min {min(times):.1f} ms over {runs} starts; "
      f"{len(libs)} shared libraries at start (ldd)")
PY
