#!/usr/bin/env bash
# The real footage of data/real-footage (4 phone videos, 1080/1088x1920, 60 Hz,
# a person balancing, cluttered lab, no empty-scene plate, no truth), end to end:
#   1. Calib_scene.toml -> cameras.json (scripts/toml-to-cameras.py, until kcgmm reads TOML);
#   2. silhouettes against each camera's temporal median (--background median), and their hull: what
#      moved; ROUTE=median (default) tracks on these; ROUTE=colour first makes the silhouettes by the
#      colours of what moved (`kcgmm silhouettes --colour-hulls`, docs/footage.md: the subject's colours
#      learnt from the median masks where their hull is seen, the room's outside a body-sized cylinder
#      about that hull) and tracks on their hull. The colour masks hold the whole subject, but the
#      tracker does no better on their hull (docs/footage.md, "The colours of what moved"), so the
#      median stays the default;
#   3. the route's visual hull and tracking: INIT=auto (default) starts from the voxels alone (`kcgmm track`
#      without --init, docs/auto-init.md); INIT=seed uses the manual seed on frame 0's hull
#      (scripts/hull-seed.py, HEIGHT and YAW chosen by eye), the route taken before auto-init existed;
#   4. model-seeded GrabCut silhouettes (--seed-poses, the median masks as prior), hull, tracking again
#      (about 75 s for the 200 masks on the 2-core machine on 2026-12-24, 12 min or more when loaded;
#      SEEDED=0 skips it);
#   5. the model over every camera's frames, every 10th frame, with the IoU of the projected model and the
#      silhouettes: OUT/overlay-*/<camera>/frame_NNNNNN.png, the four cameras side by side in
#      OUT/overlay-*/montage/, and iou.csv; with --docs the montages are copied to docs/images/real-footage/;
#      OUT/report-$ROUTE.html: the report with the camera views (docs/report.md).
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
ROUTE=${ROUTE:-median}
[[ "$ROUTE" == colour || "$ROUTE" == median ]] || { echo "real-footage.sh: ROUTE must be colour or median, not '$ROUTE'" >&2; exit 2; }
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

echo "== 1. silhouettes against the temporal median, and their hull"
read -r -a silhouette_args <<< "${SILHOUETTE_ARGS:-}"
"$K" silhouettes "${footage[@]}" --background median --out "$OUT/sil-median" "${silhouette_args[@]}" -q
"$K" carve --cameras "$OUT/cameras.json" --silhouettes "$OUT/sil-median" --voxel-size $VOXEL "${bounds[@]}" \
  --out "$OUT/frames-median" -q
if [[ $ROUTE == colour ]]; then
  echo "== 1b. silhouettes by the colours of what moved, and their hull"
  "$K" silhouettes "${footage[@]}" --colour-hulls "$OUT/frames-median" --prior "$OUT/sil-median" \
    --out "$OUT/sil-colour" -q
  "$K" carve --cameras "$OUT/cameras.json" --silhouettes "$OUT/sil-colour" --voxel-size $VOXEL "${bounds[@]}" \
    --out "$OUT/frames-colour" -q
fi
echo "== 2. track on the $ROUTE hulls (init: $INIT)"
init=()
[[ -n "${SUBJECT_HEIGHT:-}" && $INIT == auto ]] && init=(--subject-height "$SUBJECT_HEIGHT")
if [[ $INIT == seed ]]; then
  /usr/bin/python3 scripts/hull-seed.py "$OUT/frames-$ROUTE/000000.binvox" $YAW "$OUT/seed.json" $HEIGHT
  init=(--init "$OUT/seed.json")
fi
"$K" track --force --model body --frames "$OUT/frames-$ROUTE" "${init[@]}" --out "$OUT/poses-$ROUTE.jsonl"
lost_frames() {
  /usr/bin/python3 -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1]) if l.strip()]; \
l=[x["frame"] for x in r if x.get("lost", (x.get("quality") or {}).get("lost"))]; \
print(f"{sys.argv[1]}: {len(l)} of {len(r)} frames flagged lost: {l}")' "$1"
}
lost_frames "$OUT/poses-$ROUTE.jsonl"
"$K" report --poses "$OUT/poses-$ROUTE.jsonl" --frames "$OUT/frames-$ROUTE" --cameras "$OUT/cameras.json" \
  "${footage[@]:0:2}" --camera-map $MAP --silhouettes "$OUT/sil-$ROUTE" --camera-every 10 --out "$OUT/report-$ROUTE.html"
"$K" render --poses "$OUT/poses-$ROUTE.jsonl" --cameras "$OUT/cameras.json" "${footage[@]:0:2}" --camera-map $MAP \
  --silhouettes "$OUT/sil-$ROUTE" --every 10 --montage-height 480 --out "$OUT/overlay-$ROUTE"
if [[ $SEEDED == 1 ]]; then
echo "== 3. model-seeded GrabCut, hull, track"
"$K" silhouettes "${footage[@]}" --seed-poses "$OUT/poses-$ROUTE.jsonl" --prior "$OUT/sil-$ROUTE" \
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
  for f in "$OUT"/overlay-$ROUTE/montage/frame_*.png; do cp "$f" "docs/images/real-footage/$INIT-$ROUTE-$(basename "$f")"; done
  cp "$OUT/overlay-$ROUTE/iou.csv" docs/images/real-footage/iou-$INIT-$ROUTE.csv
  node scripts/report-camera-views-shot.mjs "$B/web/node_modules" "$OUT/report-$ROUTE.html" \
    docs/images/real-footage/report-camera-views.jpg
  if [[ $SEEDED == 1 ]]; then
    for f in "$OUT"/overlay-seeded/montage/frame_*.png; do cp "$f" "docs/images/real-footage/$INIT-seeded-$(basename "$f")"; done
    cp "$OUT/overlay-seeded/iou.csv" docs/images/real-footage/iou-$INIT-seeded.csv
  fi
fi
