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
# Peak RSS (kB) and wall time of one command, failing the soak when it fails.
peak_of() {
  local t0=$SECONDS
  /usr/bin/time -f %M -o "$W/time.txt" "$@" > /dev/null || { echo "soak: failed: $*" >&2; exit 1; }
  echo "$(( $(tail -1 "$W/time.txt") / 1024 )) MiB, $((SECONDS - t0)) s"
}

echo "soak: $frames frames of the synthetic hand (random motion, 0.5 cm voxels) in $W"
t0=$(date +%s)
"$K" synth hand --out "$W/seq" --motion random --seed 5 --count "$frames" -q
echo "synth: $(( $(date +%s) - t0 )) s"
t0=$(date +%s)
/usr/bin/time -f %M -o "$W/track.time" \
  "$K" track --model hand --frames "$W/seq/frames" --init "$W/seq/init.json" --out "$W/poses.jsonl" --force -q &
wrapper=$!
pid=""
at1000="" at1000_frames=0
while kill -0 $wrapper 2> /dev/null; do
  [[ -n $pid ]] || pid=$(pgrep -P $wrapper || true)
  written=0
  [ -f "$W/poses.jsonl" ] && written=$(wc -l < "$W/poses.jsonl")
  # The kernel's peak (VmHWM) of the running tracker, read once 1000 records are out.
  if [[ -z $at1000 && -n $pid ]] && (( written >= 1000 )); then
    at1000=$(rss $pid)
    at1000_frames=$written
    echo "track: peak RSS after $at1000_frames frames: $((at1000 / 1024)) MiB"
  fi
  sleep 0.2
done
wait $wrapper
peak=$(tail -1 "$W/track.time")
done_frames=$(wc -l < "$W/poses.jsonl")
echo "track: $done_frames frames in $(( $(date +%s) - t0 )) s; peak RSS of the whole run: $((peak / 1024)) MiB"
[[ $done_frames == "$frames" ]] || { echo "soak: expected $frames records" >&2; exit 1; }
# Flat: the whole run's peak within 10 % (and 16 MiB) of the peak after 1000 frames.
if [[ -n $at1000 ]] && (( at1000 > 0 )); then
  (( peak <= at1000 + at1000 / 10 + 16384 )) || { echo "soak: memory grew from $((at1000 / 1024)) to $((peak / 1024)) MiB" >&2; exit 1; }
  echo "track: memory flat ($((at1000 / 1024)) MiB at $at1000_frames frames, $((peak / 1024)) MiB at $done_frames)"
fi
echo "eval:   peak RSS $(peak_of "$K" eval --truth "$W/seq/truth.jsonl" --poses "$W/poses.jsonl" --json)"
echo "report: peak RSS $(peak_of "$K" report --poses "$W/poses.jsonl" --truth "$W/seq/truth.jsonl" --out "$W/report.html" -q), $(du -m "$W/report.html" | cut -f1) MB"
echo "export: peak RSS $(peak_of "$K" export --poses "$W/poses.jsonl" --to gltf --out "$W/poses.glb" --force -q) (gltf)"
echo "export: peak RSS $(peak_of "$K" export --poses "$W/poses.jsonl" --to bvh --out "$W/poses.bvh" --force -q) (bvh)"
