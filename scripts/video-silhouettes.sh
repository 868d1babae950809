#!/usr/bin/env bash
# Silhouettes from H.264 video against the plate, by chroma threshold: the synthetic rig's colour images
# (MakeHuman body, 4 cameras 656x490, 2 cm) of several motions, encoded by `kcgmm synth body --video`
# (libx264, yuv420p: chroma at half resolution), and the same frames as PNG. For each source and each
# chroma threshold: the masks' IoU with the rendered masks (mean over cameras and frames) and the poses
# tracked on their hulls from frame 0's joints (mean joint error, truth-lost frames), one table row each;
# then per clip and source the mean over the thresholds and how many runs lost track (more than 10
# truth-lost frames). The thresholds also make an ensemble of slightly different hulls of one motion:
# --track-args "--recovery ..." measures a tracking option on it (how often a track is lost, not one
# run's luck).
# Usage: bash scripts/video-silhouettes.sh [--build B] [--out D] [--clips "walk run kick"]
#          [--thresholds "0.12 0.18 0.25"] [--crf N] [--count N] [--track-args "ARGS"]
#          [--silhouette-args "ARGS"] [--rigs DIR] [--synth-args "ARGS"]
# --silhouette-args: more options of `kcgmm silhouettes` (e.g. "--open-radius 1"); --rigs: where the
# synthesised clips are (made there when missing; default OUT), to share them between runs;
# --synth-args: more options of `kcgmm synth body` when a clip is made (e.g. "--noise 8").
set -euo pipefail
B=build; OUT=video-silhouettes-out; CLIPS="walk run kick"; THRESHOLDS="0.12 0.15 0.18 0.20 0.25"; CRF=23; COUNT=0; TRACK_ARGS=""; SILHOUETTE_ARGS=""; RIGS=""; SYNTH_ARGS=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) B=$2; shift 2;; --out) OUT=$2; shift 2;; --clips) CLIPS=$2; shift 2;;
    --thresholds) THRESHOLDS=$2; shift 2;; --crf) CRF=$2; shift 2;; --count) COUNT=$2; shift 2;;
    --track-args) TRACK_ARGS=$2; shift 2;;
    --silhouette-args) SILHOUETTE_ARGS=$2; shift 2;; --rigs) RIGS=$2; shift 2;;
    --synth-args) SYNTH_ARGS=$2; shift 2;;
    *) echo "unknown argument: $1" >&2; exit 2;;
  esac
done
K=${KCGMM:-$B/bin/kcgmm}
declare -A BVH=([walk]=bandai-namco/dataset-2_walk_normal_001 [run]=bandai-namco/dataset-2_run_normal_001
                [kick]=bandai-namco/dataset-1_kick_normal_001 [cmu131]=cmu/131_02 [cmu01]=cmu/01_01)
mkdir -p "$OUT"
count_args=(); [ "$COUNT" -gt 0 ] && count_args=(--count "$COUNT")
read -r -a track_args <<< "$TRACK_ARGS"
read -r -a silhouette_args <<< "$SILHOUETTE_ARGS"
read -r -a synth_args <<< "$SYNTH_ARGS"
RIGS=${RIGS:-$OUT}
ROWS="$OUT/rows.md"; : > "$ROWS"
printf '| clip | source | chroma threshold | mask IoU (mean, min camera) | mean joint error (cm) | truth-lost frames | wrists (cm) |\n|---|---|---|---|---|---|---|\n'
for clip in $CLIPS; do
  W="$OUT/$clip"; R="$RIGS/$clip/rig"; mkdir -p "$W"
  [ -f "$R/truth.jsonl" ] || "$K" synth body --motion "data/mocap/${BVH[$clip]}.bvh" --out "$R" --video \
                                  --video-crf "$CRF" "${count_args[@]}" "${synth_args[@]}" -q
  for source in video images; do
    for t in $THRESHOLDS; do
      M="$W/masks-$source-$t"; P="$W/poses-$source-$t"
      rm -rf "$M" "$P"
      iou=$("$K" silhouettes --images "$R/$source" --background "$R/background" --out "$M" \
              --truth "$R/silhouettes" --chroma-threshold "$t" "${silhouette_args[@]}" -q 2>&1 | grep '^IoU')
      "$K" pipeline --cameras "$R/cameras.json" --silhouettes "$M" --init "$R/init.json" \
        --truth "$R/truth.jsonl" --out "$P" -q "${track_args[@]}" > /dev/null
      /usr/bin/python3 - "$P/eval.json" "$clip" "$source" "$t" "$iou" "$ROWS" <<'PY'
import json, re, sys
ev = json.load(open(sys.argv[1]))
means = [float(m) for m in re.findall(r'mean ([0-9.]+)', sys.argv[5])]
print(f'| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {sum(means)/len(means):.3f}, {min(means):.3f} | '
      f'{100*ev["joint_error"]["mean"]:.2f} | {ev["lost_frames"]} | '
      f'{50*(ev["per_joint"]["left_wrist"]["mean"] + ev["per_joint"]["right_wrist"]["mean"]):.1f} |', file=open(sys.argv[6], 'a'))
PY
      tail -n 1 "$ROWS"
      rm -rf "$M"  # the masks are large; the row has what they gave
    done
  done
done
echo
echo "| clip | source | runs | mean joint error over the runs (cm) | truth-lost frames | runs with > 10 lost | wrists (cm) |"
echo "|---|---|---|---|---|---|---|"
/usr/bin/python3 - "$ROWS" <<'PY'
import sys
rows = [[c.strip() for c in line.strip().strip('|').split('|')] for line in open(sys.argv[1])]
for key in dict.fromkeys((r[0], r[1]) for r in rows):
    runs = [r for r in rows if (r[0], r[1]) == key]
    errors, lost = [float(r[4]) for r in runs], [int(r[5]) for r in runs]
    wrists = [float(r[6]) for r in runs]
    print(f'| {key[0]} | {key[1]} | {len(runs)} | {sum(errors)/len(errors):.2f} | {sum(lost)} | {sum(l > 10 for l in lost)} | '
          f'{sum(wrists)/len(wrists):.1f} |')
PY
