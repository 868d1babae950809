#!/usr/bin/env bash
# The hand accuracy table of the README: the paper's wave (both M-steps), smooth
# random motions (seeds 1 and 2) and the ManipNet finger motion capture (4000
# frames), all at 0.5 cm voxels, tracked from the frame-0 truth. Long (minutes):
# a benchmark, not a test.
# Usage: [TRACK_ARGS="--joint-limit-sigma 0"] scripts/hand-accuracy.sh [KCGMM_BINARY] [OUT_DIR]
# TRACK_ARGS: extra `kcgmm track` options for every row (e.g. the limits off).
set -euo pipefail
cd "$(dirname "$0")/.."
K=${1:-build/bin/kcgmm}
OUT=${2:-out/hand-accuracy}
mkdir -p "$OUT"
run() {  # name, synth motion args..., then --m-step value via M env
  local name=$1; shift
  "$K" synth hand --out "$OUT/$name" "$@" -q
  "$K" track --force --model hand --frames "$OUT/$name/frames" --init "$OUT/$name/init.json" \
    --out "$OUT/$name/poses-${M}.jsonl" --m-step "$M" -q ${TRACK_ARGS:-}
  "$K" eval --truth "$OUT/$name/truth.jsonl" --poses "$OUT/$name/poses-${M}.jsonl" --json > "$OUT/$name/eval-${M}.json"
  /usr/bin/python3 - "$OUT/$name/eval-${M}.json" "$name" "$M" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]:<10} | {sys.argv[3]:<7} | {d['frames']['evaluated']:>5} | {d['joint_error']['mean']*100:6.3f} | "
      f"{d['center_error']['mean']*100:6.3f} | {d['angle_error_deg']['mean']:6.2f} | {d['lost_frames']} |")
PY
}
echo "| sequence   | M-step  | frames | joint cm | centre cm | angle ° | lost |"
M=default run wave --motion wave
M=paper run wave --motion wave
M=default run random-1 --motion random --seed 1
M=default run random-2 --motion random --seed 2
M=default run manipnet --motion data/hand/manipnet/cup1_rightHand.bvh
