#!/usr/bin/env bash
# Speed of every stage (issue 5; docs/performance.md): builds Release, then prints
#   1. `kcgmm bench`: ms per EM iteration for N = 1e3..1e6 x K = 4..32, 1 vs 2 threads, memory;
#   2. scripts/bench-sklearn.py: scikit-learn GaussianMixture vs kcgmm per EM iteration, N = 1e5, K = 16;
#   3. hand tracking frames/s (the paper's 430-frame wave, 16 segments, 0.5 cm voxels), 1 and 2 threads;
#   4. carving frames/s on data/capture-sample (4 cameras 656x490, 2 cm voxels).
# Usage: scripts/bench.sh [BUILD_DIR] [OUT_DIR]    (defaults: build, a fresh temporary directory)
# Timings mean something only on an otherwise idle machine: check `uptime` first.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
OUT=${2:-$(mktemp -d /tmp/kcgmm-bench.XXXXXX)}
mkdir -p "$OUT"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Release > "$OUT/cmake.log"
cmake --build "$B" -j2 --target kcgmm-cli > "$OUT/build.log"
K=$B/bin/kcgmm
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"

echo "== 1. kcgmm bench (EM on K elongated blobs, no joints; single thread unless stated)"
"$K" bench

echo "== 2. scikit-learn comparison: /usr/bin/python3 scripts/bench-sklearn.py --build $B"
/usr/bin/python3 scripts/bench-sklearn.py --build "$B"

echo "== 3. hand tracking (kcgmm synth hand --motion wave; kcgmm track --model hand), 430 frames, 0.5 cm voxels"
"$K" synth hand --out "$OUT/hand" --motion wave -q
for t in 1 2; do
  "$K" track --force --model hand --frames "$OUT/hand/frames" --init "$OUT/hand/init.json" \
    --out "$OUT/hand/poses-$t.jsonl" --threads "$t" 2>&1 | tail -1 | sed "s/^/  --threads $t: /"
done
"$K" eval --truth "$OUT/hand/truth.jsonl" --poses "$OUT/hand/poses-2.jsonl" --json |
  /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print(f\"  accuracy (2 threads): joint {d['joint_error']['mean']*100:.3f} cm, angle {d['angle_error_deg']['mean']:.2f} deg, lost {d['lost_frames']}\")"

echo "== 4. carving: kcgmm carve on data/capture-sample, 2 cm voxels, 3 m x 3 m x 2.2 m"
D=data/capture-sample
if [ -d "$D" ]; then
  "$K" carve --cameras "$D/cameras.json" --silhouettes "$D/silhouettes" --voxel-size 0.02 \
    --bounds -1.5 3.6 0 1.5 6.6 2.2 --out "$OUT/carve" --quiet | sed 's/^/  /'
else
  echo "  skipped: $D not found"
fi
echo "== outputs in $OUT"
