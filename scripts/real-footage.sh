#!/usr/bin/env bash
# The real footage of data/real-footage (4 phone videos, 1080/1088x1920, 60 Hz,
# a person balancing, cluttered lab, no empty-scene plate, no truth), end to end:
#   1. Calib_scene.toml -> cameras.json (scripts/toml-to-cameras.py, until kcgmm reads TOML);
#   2. silhouettes against each camera's temporal median (--background median);
#   3. the visual hull and tracking: INIT=auto (default) starts from the voxels alone (`kcgmm track`
#      without --init, docs/auto-init.md); INIT=seed uses the manual seed on frame 0's hull
#      (scripts/hull-seed.py, HEIGHT and YAW chosen by eye), the route taken before auto-init existed;
#   4. model-seeded GrabCut silhouettes (--seed-poses, the median masks as prior), hull, tracking again
#      (about 75 s for the 200 masks on the 2-core machine on 2026-12-24, 12 min or more when loaded;
#      SEEDED=0 skips it);
#   5. the model over every camera's frames, every 10th frame, with the IoU of the projected model and the
#      silhouettes: OUT/overlay-*/<camera>/frame_NNNNNN.png, the four cameras side by side in
#      OUT/overlay-*/montage/, and iou.csv; with --docs the montages are copied to docs/images/real-footage/;
#      OUT/report-median.html: the report with the camera views (docs/report.md).
# SILHOUETTE_ARGS: more options of step 2's `kcgmm silhouettes` (e.g. "--open-radius 1").
# SUBJECT_HEIGHT: with INIT=auto, the subject's standing height in metres when it is known
#   (`kcgmm track --subject-height`: the lengths scaled to it, not searched on the hull).
# Usage: bash scripts/real-footage.sh [BUILD_DIR] [OUT_DIR] [--docs]     (from the repository root)
set -euo pipefail
B=${1:-build}
OUT=${2:-real-footage-out}
DOCS=0
[[ "${3:-}" == "--docs" ]] && DOCS=1
K=$B/bin/kcgmm
D=data/real-footage
MAP=int_cam01_img=cam01,int_cam02_img=cam02,int_cam03_img=cam03,int_cam04_img=cam04
INIT=${INIT:-auto}
SEEDED=${SEEDED:-1}
[[ "$INIT" == auto || "$INIT" == seed ]] || { echo "real-footage.sh: INIT must be auto or seed, not '$INIT'" >&2; exit 2; }
# INIT=seed, the manual seed: the subject's height, because the median hull
# misses what the subject never uncovers (its frame-0 hull is 1.10 m tall), and the yaw (degrees, 0 =
# facing -y), both chosen by looking at frame 0's overlays; the position comes from the hull.
YAW=${YAW:-0}
HEIGHT=${HEIGHT:-1.80}
VOXEL=${VOXEL:-0.02}
# The lab is large: the volume where the subject stands (metres, Z up), found from the median hull.
BOUNDS=${BOUNDS:-}
mkdir -p "$OUT"
T0=$(date +%s)

/usr/bin/python3 scripts/toml-to-cameras.py $D/Calib_scene.toml "$OUT/cameras.json"
footage=(--images $D --cameras "$OUT/cameras.json" --camera-map $MAP)
bounds=()
[[ -n "$BOUNDS" ]] && bounds=(--bounds $BOUNDS)

echo "== 1. silhouettes against the temporal median"
read -r -a silhouette_args <<< "${SILHOUETTE_ARGS:-}"
"$K" silhouettes "${footage[@]}" --background median --out "$OUT/sil-median" "${silhouette_args[@]}" -q
echo "== 2. hull, track (init: $INIT)"
"$K" carve --cameras "$OUT/cameras.json" --silhouettes "$OUT/sil-median" --voxel-size $VOXEL "${bounds[@]}" \
  --out "$OUT/frames-median" -q
init=()
[[ -n "${SUBJECT_HEIGHT:-}" && $INIT == auto ]] && init=(--subject-height "$SUBJECT_HEIGHT")
if [[ $INIT == seed ]]; then
  /usr/bin/python3 scripts/hull-seed.py "$OUT/frames-median/000000.binvox" $YAW "$OUT/seed.json" $HEIGHT
  init=(--init "$OUT/seed.json")
fi
"$K" track --force --model body --frames "$OUT/frames-median" "${init[@]}" --out "$OUT/poses-median.jsonl"
# The tracker's own judgement, without truth: the records' "lost" flag (in "quality", docs/auto-init.md).
lost_frames() {
  /usr/bin/python3 -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1]) if l.strip()]; \
l=[x["frame"] for x in r if x.get("lost", (x.get("quality") or {}).get("lost"))]; \
print(f"{sys.argv[1]}: {len(l)} of {len(r)} frames flagged lost: {l}")' "$1"
}
lost_frames "$OUT/poses-median.jsonl"
# The HTML report with the camera views (a picture of every 10th frame, the IoU of every frame).
"$K" report --poses "$OUT/poses-median.jsonl" --frames "$OUT/frames-median" --cameras "$OUT/cameras.json" \
  "${footage[@]:0:2}" --camera-map $MAP --silhouettes "$OUT/sil-median" --camera-every 10 --out "$OUT/report-median.html"
"$K" render --poses "$OUT/poses-median.jsonl" --cameras "$OUT/cameras.json" "${footage[@]:0:2}" --camera-map $MAP \
  --silhouettes "$OUT/sil-median" --every 10 --montage-height 480 --out "$OUT/overlay-median"
if [[ $SEEDED == 1 ]]; then
echo "== 3. model-seeded GrabCut, hull, track"
"$K" silhouettes "${footage[@]}" --seed-poses "$OUT/poses-median.jsonl" --prior "$OUT/sil-median" \
  --out "$OUT/sil-seeded" -q
"$K" carve --cameras "$OUT/cameras.json" --silhouettes "$OUT/sil-seeded" --voxel-size $VOXEL "${bounds[@]}" \
  --out "$OUT/frames-seeded" -q
"$K" track --force --model body --frames "$OUT/frames-seeded" "${init[@]}" --out "$OUT/poses-seeded.jsonl" -q
lost_frames "$OUT/poses-seeded.jsonl"
"$K" render --poses "$OUT/poses-seeded.jsonl" --cameras "$OUT/cameras.json" "${footage[@]:0:2}" --camera-map $MAP \
  --silhouettes "$OUT/sil-seeded" --every 10 --montage-height 480 --out "$OUT/overlay-seeded"
fi
echo "done in $(( $(date +%s) - T0 )) s -> $OUT"
if [[ $DOCS == 1 ]]; then
  mkdir -p docs/images/real-footage
  # auto- / seed- prefixes: the two initialisations' pictures side by side in the docs.
  for f in "$OUT"/overlay-median/montage/frame_*.png; do cp "$f" "docs/images/real-footage/$INIT-median-$(basename "$f")"; done
  cp "$OUT/overlay-median/iou.csv" docs/images/real-footage/iou-$INIT-median.csv
  node scripts/report-camera-views-shot.mjs "$B/web/node_modules" "$OUT/report-median.html" \
    docs/images/real-footage/report-camera-views.jpg
  if [[ $SEEDED == 1 ]]; then
    for f in "$OUT"/overlay-seeded/montage/frame_*.png; do cp "$f" "docs/images/real-footage/$INIT-seeded-$(basename "$f")"; done
    cp "$OUT/overlay-seeded/iou.csv" docs/images/real-footage/iou-$INIT-seeded.csv
  fi
fi
