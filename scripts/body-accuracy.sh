#!/usr/bin/env bash
# Body accuracy per clip (issue 3): every clip in data/mocap/ drives the
# MakeHuman body in the synthetic 4-camera rig (`kcgmm synth body`), its rendered
# silhouettes are carved at 2 cm (`kcgmm carve`), the body model is tracked from
# frame 0's joints only (`kcgmm track --model body --init init.json`) and scored
# against the posed MakeHuman skeleton (`kcgmm eval --relative-to pelvis`).
# With --images the walk is also run from colour images through
# `kcgmm pipeline` (HSI silhouettes extracted, not the rendered masks).
# With --auto-init every run starts without --init (the start pose and the
# body's size found from the voxels, docs/auto-init.md); the table gains the
# auto-init's cost in seconds (its first frame) and the chosen hypothesis is kept
# in DIR/<clip>/track.log.
#
#   bash scripts/body-accuracy.sh [--images] [--auto-init] [--clips "walk run"] [--out DIR] [--track-args "--tolerance 1e-5"] [--reuse]  [--prepare-only]
#
# --reuse keeps a clip's synthesised and carved frames from an earlier run in DIR
# (only tracking and evaluation run again): for comparing tracking options.
# --prepare-only synthesises and carves (DIR/<clip>/frames, truth.jsonl) and
# tracks nothing (scripts/chunk-accuracy.sh starts from there).
#
# Prints a Markdown table (cm; lost = mean joint error > 15 cm; flagged lost = the
# frames the tracker's own rule flagged, quality.hpp; track frames/s = frames over the whole
# `kcgmm track` process's wall time, loop frames/s = its tracking loop's own rate from its summary
# line, without the process start and the calibrations) and leaves every
# run's files under DIR (default body-accuracy/). Needs a built ./build/bin/kcgmm
# (bash scripts/build.sh). Takes a few minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
OUT=body-accuracy
IMAGES=0
REUSE=0
AUTO=0
PREPARE=0
CLIPS="walk run kick cmu131 cmu01"
TRACK_ARGS=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --images) IMAGES=1 ;;
    --auto-init) AUTO=1 ;;
    --clips) CLIPS="$2"; shift ;;
    --out) OUT="$2"; shift ;;
    --track-args) TRACK_ARGS="$2"; shift ;;
    --reuse) REUSE=1 ;;
    --prepare-only) PREPARE=1 ;;
    *) echo "usage: $0 [--images] [--auto-init] [--clips \"walk run kick cmu131 cmu01\"] [--out DIR] [--track-args ARGS] [--reuse] [--prepare-only]" >&2; exit 2 ;;
  esac
  shift
done
[[ -x $K ]] || { echo "$K not found: run bash scripts/build.sh first" >&2; exit 1; }
# shellcheck source=scripts/body-clips.sh
source scripts/body-clips.sh  # FILE, EXTRA, LABEL
PY=/usr/bin/python3
mkdir -p "$OUT"
row() {  # label dir seconds
  "$PY" - "$1" "$2/eval.json" "$3" "$2/track.log" "$AUTO" <<'EOF'
import json, os, re, sys
label, path, seconds, log, auto = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5] == "1"
text = open(log, errors="replace").read() if os.path.exists(log) else ""
init = ""
if auto:  # the search's seconds, from its stderr line
    m = re.search(r"hypotheses in ([0-9.]+) s", text)
    init = f" {m.group(1)} |" if m else " ? |"
# The tracking loop's own rate (the summary line of `kcgmm track`): without the
# process start (about 0.1 s of shared-library loading), the width calibration
# and the joint convention, which the process time includes.
m = re.search(r"frames, mean objective .*\(([0-9.]+) frames/s\)", text)
loop = f"{float(m.group(1)):.0f}" if m else "-"
r = json.load(open(path))
a, rel = r["joint_error"], r.get("relative_joint_error") or {}
frames = r["frames"]["evaluated"]
flags = r.get("lost_flags")
flagged = f"{len(flags['flagged_list'])}" if flags else "-"
print(f"| {label} | {frames} | {100*a['mean']:.2f} | {100*a['rms']:.2f} | {100*a['p95']:.2f} | "
      f"{100*rel.get('mean', float('nan')):.2f} | {100*a['max']:.2f} | {r['lost_frames']} | {flagged} | "
      f"{frames/seconds:.0f} | {loop} |{init}")
EOF
}
if [[ $AUTO == 1 ]]; then
  echo "| clip | frames | mean | RMS | 95th pct | relative mean | max | lost | flagged lost | track frames/s | loop frames/s | auto-init s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
else
  echo "| clip | frames | mean | RMS | 95th pct | relative mean | max | lost | flagged lost | track frames/s | loop frames/s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
fi
for clip in $CLIPS; do
  d="$OUT/$clip"
  if [[ $REUSE == 0 || ! -f $d/carve.txt ]]; then
    rm -rf "$d"
    # shellcheck disable=SC2086
    "$K" synth body --motion "${FILE[$clip]}" --out "$d" --no-images -q ${EXTRA[$clip]:-}
    "$K" carve --cameras "$d/cameras.json" --silhouettes "$d/silhouettes" --voxel-size 0.02 --out "$d/frames" --quiet > "$d/carve.txt"
  fi
  [[ $PREPARE == 1 ]] && continue
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  rm -f "$d/track.log"
  if [[ $AUTO == 1 ]]; then
    "$K" track --force --model body --frames "$d/frames" --out "$d/poses.jsonl" $TRACK_ARGS 2> "$d/track.log"
  else
    "$K" track --force --model body --frames "$d/frames" --init "$d/init.json" --out "$d/poses.jsonl" $TRACK_ARGS 2> "$d/track.log"
  fi
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  "$K" eval --truth "$d/truth.jsonl" --poses "$d/poses.jsonl" --relative-to pelvis --json --out "$d/eval.json"
  row "${LABEL[$clip]}" "$d" "$seconds"
done
if [[ $IMAGES == 1 ]]; then
  d="$OUT/walk-images"
  rm -rf "$d"
  "$K" synth body --motion "${FILE[walk]}" --out "$d/capture" -q
  start=$(date +%s.%N)
  if [[ $AUTO == 1 ]]; then
    "$K" pipeline --force --cameras "$d/capture/cameras.json" --images "$d/capture/images" --background "$d/capture/background" \
      --out "$d" $TRACK_ARGS > /dev/null 2> "$d/track.log"
  else
    "$K" pipeline --force --cameras "$d/capture/cameras.json" --images "$d/capture/images" --background "$d/capture/background" \
      --init "$d/capture/init.json" --out "$d" --quiet $TRACK_ARGS > /dev/null
  fi
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  "$K" eval --truth "$d/capture/truth.jsonl" --poses "$d/poses.jsonl" --relative-to pelvis --json --out "$d/eval.json"
  row "Bandai walk, from colour images (pipeline)" "$d" "$seconds"
fi
