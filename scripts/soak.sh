#!/usr/bin/env bash
# Soak (issue 12 item 4): a long synthetic hand sequence tracked in one run,
# its peak RSS (VmHWM) sampled after 1 000 frames and at the end — memory must
# stay flat —, then eval, report and export run on the whole poses file with
# their own peak RSS. Prints one line per measurement.
#
#   bash scripts/soak.sh [FRAMES] [BUILD] [WORK]    default 10000 frames, build/, a temp dir
#
# About 150 MB of frames on disk for 10 000 frames; a few minutes on a quiet
# 2-core machine.
set -euo pipefail
frames=${1:-10000}
K=$(cd "${2:-build}" && pwd)/bin/kcgmm
W=${3:-$(mktemp -d /tmp/kcgmm-soak.XXXXXX)}
mkdir -p "$W"
rss() { awk '/VmHWM/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }  # kB
peak_of() { /usr/bin/time -f %M "$@" 2> "$W/time.txt" > /dev/null; tail -1 "$W/time.txt"; }  # kB

echo "soak: $frames frames of the synthetic hand (random motion, 0.5 cm voxels) in $W"
t0=$(date +%s)
"$K" synth hand --out "$W/seq" --motion random --seed 5 --frames "$frames" -q
echo "synth: $(( $(date +%s) - t0 )) s"
t0=$(date +%s)
"$K" track --model hand --frames "$W/seq/frames" --init "$W/seq/init.json" --out "$W/poses.jsonl" --force -q &
pid=$!
at1000=""
peak=0
while kill -0 $pid 2> /dev/null; do
  now=$(rss $pid)
  [[ $now =~ ^[0-9]+$ ]] && (( now > peak )) && peak=$now
  if [[ -z $at1000 ]] && (( $(wc -l < "$W/poses.jsonl" 2> /dev/null || echo 0) >= 1000 )); then
    at1000=$peak
    echo "track: peak RSS after 1000 frames: $((at1000 / 1024)) MiB"
  fi
  sleep 0.2
done
wait $pid
done_frames=$(wc -l < "$W/poses.jsonl")
echo "track: $done_frames frames in $(( $(date +%s) - t0 )) s; peak RSS at the end ($done_frames frames): $((peak / 1024)) MiB (sampled every 0.2 s)"
[[ $done_frames == "$frames" ]] || { echo "soak: expected $frames records" >&2; exit 1; }
echo "eval:   peak RSS $(( $(peak_of "$K" eval --truth "$W/seq/truth.jsonl" --poses "$W/poses.jsonl" --json) / 1024 )) MiB"
echo "report: peak RSS $(( $(peak_of "$K" report --poses "$W/poses.jsonl" --truth "$W/seq/truth.jsonl" --out "$W/report.html" -q) / 1024 )) MiB, $(du -m "$W/report.html" | cut -f1) MB"
echo "export: peak RSS $(( $(peak_of "$K" export --poses "$W/poses.jsonl" --to gltf --out "$W/poses.glb" --force -q) / 1024 )) MiB (gltf)"
echo "export: peak RSS $(( $(peak_of "$K" export --poses "$W/poses.jsonl" --to bvh --out "$W/poses.bvh" --force -q) / 1024 )) MiB (bvh)"
