#!/usr/bin/env bash
# The whole pipeline's speed from colour images (issue 14): the synthetic
# 4-camera rig's walk (`kcgmm synth body` on the Bandai walk, colour images and
# background plate as scripts/body-accuracy.sh --images makes them; made once,
# cached in DIR) through `kcgmm pipeline --init` in three ways, best of RUNS:
#   staged     --staged: silhouettes, carve, track over the whole sequence through files
#   serial     --serial: frame by frame in memory, one stage after the other
#   pipelined  the default: frame by frame, the stages of successive frames overlapped
# Prints per way: frames/s (frames / the command's wall time, startup included),
# the steady rate (records 5 to the last, by their written_ms: no startup) and,
# from --timing (docs/pipeline.md), the latency per frame (images read to
# pose written) median and 95th percentile, and each stage's mean ms per frame
# (decode, silhouettes, carve, track), which says what bounds the rate. The
# run with the best frames/s is the one reported. Poses of every way are
# checked identical (apart from "seconds") against the staged run.
#
#   bash scripts/pipeline-speed.sh [--out DIR] [--frames N] [--runs 3] [--args "--workers 2"]
#
# --plate-free also times the plate-free route's segmentation (issue 14 asks
# its own figure): `kcgmm silhouettes --seed-poses` (model-seeded GrabCut,
# docs/footage.md) on the same images, seeded by the staged run's poses (a
# live loop seeds each frame with the previous pose: the same work), best of
# RUNS, in ms per frame with decoding; with the serial run's carve and track
# ms it gives the route's one-core bound in frames/s.
#
# Needs a built ./build/bin/kcgmm. Quote what it prints with the machine's load.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
OUT=${TMPDIR:-/tmp}/kcgmm-pipeline-speed
FRAMES=0
RUNS=3
ARGS=""
PLATE_FREE=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift ;;
    --frames) FRAMES="$2"; shift ;;
    --runs) RUNS="$2"; shift ;;
    --args) ARGS="$2"; shift ;;
    --plate-free) PLATE_FREE=1 ;;
    *) echo "usage: $0 [--out DIR] [--frames N] [--runs 3] [--args \"PIPELINE ARGS\"] [--plate-free]" >&2; exit 2 ;;
  esac
  shift
done
[[ -x $K ]] || { echo "$K not found: run bash scripts/build.sh first" >&2; exit 1; }
CLIP=data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh
C=$OUT/capture-$FRAMES
if [[ ! -s $C/init.json ]]; then
  rm -rf "$C"
  frames=()
  [[ $FRAMES != 0 ]] && frames=(--count "$FRAMES")
  "$K" synth body --motion $CLIP --out "$C" "${frames[@]}" -q
fi
common=(--force --cameras "$C/cameras.json" --images "$C/images" --background "$C/background" --init "$C/init.json" -q)
for way in staged serial pipelined; do
  for run in $(seq "$RUNS"); do
    d=$OUT/$way-$run
    extra=()
    case $way in
      staged) extra=(--staged) ;;
      serial) extra=(--serial --timing "$d.timing.jsonl") ;;
      pipelined) extra=(--timing "$d.timing.jsonl") ;;
    esac
    start=$(date +%s.%N)
    # shellcheck disable=SC2086
    "$K" pipeline "${common[@]}" "${extra[@]}" --out "$d" $ARGS
    echo "$(date +%s.%N) - $start" | bc > "$d.seconds"
  done
done
if (( PLATE_FREE )); then
  for run in $(seq "$RUNS"); do
    d=$OUT/seeded-$run
    rm -rf "$d"
    start=$(date +%s.%N)
    "$K" silhouettes --images "$C/images" --cameras "$C/cameras.json" --seed-poses "$OUT/staged-1/poses.jsonl" \
      --out "$d" -q
    echo "$(date +%s.%N) - $start" | bc > "$d.seconds"
  done
fi
/usr/bin/python3 - "$OUT" "$RUNS" "$C" "$PLATE_FREE" <<'PY'
import json, os, statistics, sys
out, runs, capture, plate_free = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4] == "1"
import os
def strip(v, run):
    # "seconds" differ; "source" names the frame inside each run's own folder.
    if isinstance(v, dict):
        return {k: (os.path.relpath(x, run) if k == "source" else strip(x, run)) for k, x in v.items() if k != "seconds"}
    if isinstance(v, list): return [strip(x, run) for x in v]
    return v
def poses(d): return [strip(json.loads(l), d) for l in open(f"{d}/poses.jsonl")]
reference = poses(f"{out}/staged-1")
frames = len(reference)
print(f"{frames} frames of the synthetic walk, 4 cameras, from colour images (PNG), {capture}; best of {runs}")
print("| way | frames/s | steady frames/s | latency median / 95th (ms) | decode | silhouettes | carve | track (ms per frame) |")
print("|---|---|---|---|---|---|---|---|")
for way in ("staged", "serial", "pipelined"):
    best = None
    for r in range(1, runs + 1):
        d = f"{out}/{way}-{r}"
        assert poses(d) == reference, f"{d}/poses.jsonl differs from the staged run's"
        seconds = float(open(f"{d}.seconds").read())
        if best is None or seconds < best[0]: best = (seconds, d)
    seconds, d = best
    cells = [way, f"{frames / seconds:.1f}"]
    if os.path.exists(f"{d}.timing.jsonl"):
        t = [json.loads(l) for l in open(f"{d}.timing.jsonl")]
        # Without the startup and the first frames: records 5 .. last, by when each was written.
        written = [r["written_ms"] for r in t]
        steady = 1000 * (len(written) - 6) / (written[-1] - written[5]) if len(written) > 10 else float("nan")
        cells.append(f"{steady:.1f}")
        lat = sorted(r["latency_ms"] for r in t)
        p95 = lat[min(len(lat) - 1, int(round(0.95 * (len(lat) - 1))))]
        cells.append(f"{statistics.median(lat):.1f} / {p95:.1f}")
        cells += [f"{statistics.mean(r[k] for r in t):.2f}" for k in ("decode_ms", "segment_ms", "carve_ms", "track_ms")]
    else:
        cells += ["", "(whole sequence first)", "", "", "", ""]
    print("| " + " | ".join(cells) + " |")
if plate_free:
    seconds = min(float(open(f"{out}/seeded-{r}.seconds").read()) for r in range(1, runs + 1))
    t = [json.loads(l) for l in open(f"{out}/serial-1.timing.jsonl")]
    rest = statistics.mean(r["carve_ms"] + r["track_ms"] for r in t)
    seg = 1000 * seconds / frames
    print(f"plate-free segmentation (silhouettes --seed-poses, decode included): {seg:.0f} ms per frame "
          f"({frames / seconds:.2f} frames/s), best of {runs}; with the serial run's carve + track ({rest:.1f} ms) "
          f"the route's one-core bound is {1000 / (seg + rest):.2f} frames/s")
PY
