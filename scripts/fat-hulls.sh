#!/usr/bin/env bash
# Issue 11 item 7 with truth: does the tracker, started at the right pose, stay
# on a hull fatter than the body? A real 4-camera hull is fatter than the body
# (segmentation that overshoots, calibration error): here each clip's rendered
# masks are grown by 1, 2, 3 pixels before carving (`kcgmm carve --grow N`),
# which makes hulls up to about three times the body's volume, ghost volumes
# grown with them; the body is tracked from frame 0's joints at the default
# options and with the outlier weight estimated (`--outlier-weight auto`), and
# scored against the truth.
#   bash scripts/fat-hulls.sh --out D [--clips "walk run kick cmu131 cmu01"] [--grow "0 1 2 3"]
#        [--count N] [--track-args "..."]
# D holds the clips of `bash scripts/body-accuracy.sh --prepare-only --out D`
# (D/<clip>/cameras.json, silhouettes/, frames/, truth.jsonl, init.json); the
# grown hulls go to D/<clip>/fat/grow-N/, the runs beside them. Grow 0 is the
# clip's own hull. Prints a Markdown table: the hull's mean volume (m^3) and its
# ratio to the clip's own, and per option set the mean joint error (cm), the
# truth-lost frames (mean error > 15 cm) and the frames the tracker flags lost.
# Needs ./build/bin/kcgmm (or $KCGMM). About 5 minutes for all clips on 2 cores.
set -euo pipefail
K=${KCGMM:-./build/bin/kcgmm}
OUT=""
CLIPS="walk run kick cmu131 cmu01"
GROW="0 1 2 3"
COUNT=0
TRACK_ARGS=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --clips) CLIPS=$2; shift 2 ;;
    --grow) GROW=$2; shift 2 ;;
    --count) COUNT=$2; shift 2 ;;
    --track-args) TRACK_ARGS=$2; shift 2 ;;
    *) echo "fat-hulls.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n "$OUT" ]] || { echo "fat-hulls.sh: --out D is required (D from body-accuracy.sh --prepare-only)" >&2; exit 2; }
PY=/usr/bin/python3
read -r -a track_args <<< "$TRACK_ARGS"

# mean occupied volume (m^3) of a carve's summary line
volume() { sed -n 's/.*(mean \([0-9.]*\) m^3).*/\1/p' "$1"; }

echo "| clip | grow (px) | hull m³ | × own | default: cm | truth-lost | flagged | outlier auto: cm | truth-lost | flagged | auto's w |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for clip in $CLIPS; do
  C=$OUT/$clip
  [[ -f $C/init.json && -d $C/silhouettes ]] || { echo "fat-hulls.sh: $C: not prepared (run body-accuracy.sh --prepare-only --out $OUT)" >&2; exit 2; }
  own=$(volume "$C/carve.txt")  # the clip's own hull (body-accuracy.sh's carve)
  for g in $GROW; do
    F=$C/fat/grow-$g
    mkdir -p "$F"
    if [[ $g == 0 ]]; then
      frames=$C/frames
      cp "$C/carve.txt" "$F/carve.txt"  # body-accuracy.sh's carve of the clip's own hull
    else
      frames=$F/frames
      "$K" carve --cameras "$C/cameras.json" --silhouettes "$C/silhouettes" --grow "$g" --out "$frames" -q > "$F/carve.txt"
    fi
    v=$(volume "$F/carve.txt")
    row="| $clip | $g | $v | $($PY -c "print(f'{$v / $own:.2f}')")"
    for set in default auto; do
      extra=()
      [[ $set == auto ]] && extra=(--outlier-weight auto)
      count=()
      [[ $COUNT -gt 0 ]] && count=(--count "$COUNT")
      "$K" track --force --model body --frames "$frames" --init "$C/init.json" "${count[@]}" "${extra[@]}" \
        "${track_args[@]}" --out "$F/poses-$set.jsonl" -q
      "$K" eval --truth "$C/truth.jsonl" --poses "$F/poses-$set.jsonl" --relative-to pelvis --json --out "$F/eval-$set.json"
      row+=$($PY - "$F/eval-$set.json" "$F/poses-$set.jsonl" "$set" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
q = [json.loads(l)["quality"] for l in open(sys.argv[2]) if l.strip()]
flagged = sum(1 for x in q if x.get("lost"))
w = sum(x.get("outlier_weight", 0) for x in q) / len(q)
out = f" | {100 * e['joint_error']['mean']:.2f} | {e['lost_frames']} | {flagged}"
if sys.argv[3] == "auto":
    out += f" | {w:.3f}"
print(out, end="")
PY
)
    done
    echo "$row |"
  done
done
