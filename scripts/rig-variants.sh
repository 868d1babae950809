#!/usr/bin/env bash
# The body clips on rigs the tracker was not tuned on. Every figure of the README's body table comes from one
# synthetic rig: 4 cameras at the corners of the subject's square, each clip at its own rate (Bandai 30 Hz,
# CMU 120 Hz taken every 2nd frame). Users' rigs differ, so this script makes each clip again with one thing
# changed and tracks it as scripts/start-spread.py does (four starts, from the truth's joints and without --init):
#   c3, c6, c8  3, 6 or 8 cameras evenly around the subject instead of 4;
#   half        half the capture rate (every 2nd frame of the default: Bandai 15 Hz, CMU 30 Hz), so each
#               frame moves twice as far;
#   v1, v3      the 4-camera rig's silhouettes carved at 1 or 3 cm instead of 2 (v<cm>).
# About 12 minutes for c3 c6 c8 half v3 on the 2-core machine; v1 (8 times the voxels) 5 minutes more for its
# runs from the joints alone.
# Usage: bash scripts/rig-variants.sh --out DIR [--clips "walk run kick cmu131 cmu01"]
#            [--variants "c3 c6 c8 half v1 v3"] [--starts "0 10 20 30"] [--prepare-only]
# Writes DIR/<variant>/<clip>/ (synth body --no-images, then carve at 2 cm) and prints, per variant, the two
# tables of start-spread.py (from the joints, then --auto-init). Needs ./build/bin/kcgmm (or $KCGMM).
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
OUT=""
CLIPS="walk run kick cmu131 cmu01"
VARIANTS="c3 c6 c8 half v1 v3"
STARTS="0 10 20 30"
PREPARE=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift ;;
    --clips) CLIPS="$2"; shift ;;
    --variants) VARIANTS="$2"; shift ;;
    --starts) STARTS="$2"; shift ;;
    --prepare-only) PREPARE=1 ;;
    *) echo "usage: $0 --out DIR [--clips \"...\"] [--variants \"c3 c6 c8 half v1 v3\"] [--starts \"0 10 20 30\"] [--prepare-only]" >&2
       exit 2 ;;
  esac
  shift
done
[[ -n $OUT ]] || { echo "$0: --out DIR is required" >&2; exit 2; }
[[ -x $K ]] || { echo "$K not found: run bash scripts/build.sh first" >&2; exit 1; }
# shellcheck source=scripts/body-clips.sh
source scripts/body-clips.sh  # FILE, EXTRA, EVERY
for variant in $VARIANTS; do
  voxel=0.02
  case "$variant" in
    c[0-9]*) opts=(--camera-count "${variant#c}") ;;
    half) opts=() ;;
    v[0-9]*) opts=(); voxel=$(echo "${variant#v} / 100" | bc -l) ;;
    *) echo "$0: unknown variant '$variant' (c<N>, half or v<cm>)" >&2; exit 2 ;;
  esac
  for clip in $CLIPS; do
    [[ -n ${FILE[$clip]:-} ]] || { echo "$0: unknown clip '$clip'" >&2; exit 2; }
    d="$OUT/$variant/$clip"
    if [[ ! -f $d/carve.txt ]]; then
      rm -rf "$d"
      extra=("${opts[@]}")
      [[ $variant == half ]] && extra=(--every $((2 * ${EVERY[$clip]})))
      # shellcheck disable=SC2086
      "$K" synth body --motion "${FILE[$clip]}" --out "$d" --no-images -q ${EXTRA[$clip]:-} "${extra[@]}"
      "$K" carve --cameras "$d/cameras.json" --silhouettes "$d/silhouettes" --voxel-size "$voxel" --out "$d/frames" \
        --quiet > "$d/carve.txt"
    fi
  done
  [[ $PREPARE == 1 ]] && continue
  echo "== $variant"
  KCGMM=$K /usr/bin/python3 scripts/start-spread.py --out "$OUT/$variant" --clips "$CLIPS" --starts "$STARTS"
  KCGMM=$K /usr/bin/python3 scripts/start-spread.py --out "$OUT/$variant" --clips "$CLIPS" --starts "$STARTS" --auto-init
done
