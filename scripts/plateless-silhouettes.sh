#!/usr/bin/env bash
# Silhouettes without a plate, measured where a plate exists: the synthetic rig's colour images (MakeHuman
# body, 4 cameras 656x490) of a walk (the subject crosses the rig) and of the kick clip (kicks balancing on
# one leg: the subject stays near one spot, as in data/real-footage). Each route's masks are compared with the
# rendered masks (IoU per camera, mean and min over the frames):
#   plate   HSI subtraction against the rendered empty-scene plate (the reference);
#   median  against each camera's temporal median (--background median), no plate;
#   seeded  model-seeded GrabCut (--seed-poses) with the median masks as prior, seeded by the poses tracked
#           on the median masks' hull (from the clip's frame-0 joints);
#   colour  the colours of what moved (--colour-hulls): the subject's colours learnt from the median masks
#           where their hull (kcgmm carve) is seen, the room's outside a body-sized cylinder about it; refused
#           with a message where too little moved (the kick: its median masks are almost empty);
# and the tracking error of each route's poses against the truth.
# Usage: [PIPELINE_ARGS="..."] bash scripts/plateless-silhouettes.sh [BUILD_DIR] [OUT_DIR] [FRAMES]
# (PIPELINE_ARGS: extra options of every `kcgmm pipeline` run, e.g. --no-recovery)
set -euo pipefail
B=${1:-build}
OUT=${2:-plateless-out}
FRAMES=${3:-40}
K=$B/bin/kcgmm
read -r -a pipeline_args <<< "${PIPELINE_ARGS:-}"  # e.g. PIPELINE_ARGS=--no-recovery (session 25's figures)
mkdir -p "$OUT"
for clip in dataset-2_walk_normal_001 dataset-1_kick_normal_001; do
  W="$OUT/$clip"
  echo "== $clip ($FRAMES frames)"
  "$K" synth body --motion data/mocap/bandai-namco/$clip.bvh --out "$W/rig" --count $FRAMES -q
  echo "-- plate";  "$K" silhouettes --images "$W/rig/images" --background "$W/rig/background" --out "$W/plate" \
                      --truth "$W/rig/silhouettes" -q
  echo "-- median"; "$K" silhouettes --images "$W/rig/images" --background median --out "$W/median" \
                      --truth "$W/rig/silhouettes" -q
  for route in plate median; do
    "$K" pipeline --cameras "$W/rig/cameras.json" --silhouettes "$W/$route" --init "$W/rig/init.json" \
      --truth "$W/rig/truth.jsonl" --out "$W/run-$route" "${pipeline_args[@]}" -q > /dev/null
  done
  echo "-- seeded"; "$K" silhouettes --images "$W/rig/images" --cameras "$W/rig/cameras.json" \
                      --seed-poses "$W/run-median/poses.jsonl" --prior "$W/median" --out "$W/seeded" \
                      --truth "$W/rig/silhouettes" -q
  "$K" pipeline --cameras "$W/rig/cameras.json" --silhouettes "$W/seeded" --init "$W/rig/init.json" \
    --truth "$W/rig/truth.jsonl" --out "$W/run-seeded" "${pipeline_args[@]}" -q > /dev/null
  routes=(plate median seeded)
  echo "-- colour"; "$K" carve --cameras "$W/rig/cameras.json" --silhouettes "$W/median" --voxel-size 0.02 \
                      --out "$W/frames-median" -q > /dev/null
  if "$K" silhouettes --images "$W/rig/images" --cameras "$W/rig/cameras.json" --colour-hulls "$W/frames-median" \
       --prior "$W/median" --out "$W/colour" --truth "$W/rig/silhouettes" -q; then
    "$K" pipeline --cameras "$W/rig/cameras.json" --silhouettes "$W/colour" --init "$W/rig/init.json" \
      --truth "$W/rig/truth.jsonl" --out "$W/run-colour" "${pipeline_args[@]}" -q > /dev/null
    routes+=(colour)
  fi
  for route in "${routes[@]}"; do
    /usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f'tracking on the {sys.argv[2]} masks: mean joint error {100*r[\"joint_error\"][\"mean\"]:.2f} cm, lost {r[\"lost_frames\"]}')" \
      "$W/run-$route/eval.json" $route
  done
done
