#!/usr/bin/env bash
# "Behaviour unchanged" check for refactors (issue 10): tracks fixed inputs with
# a built kcgmm and compares the poses files, record by record with every
# "seconds" field removed (wall-clock time is the only field allowed to differ),
# against those of a reference build.
#
#   bash scripts/identical-poses.sh --save REF_DIR      # with the build before the change
#   bash scripts/identical-poses.sh --compare REF_DIR   # with the build after it: exit 1 on any difference
#
# Runs (inputs made once into REF_DIR/inputs by the same binary, reused after):
#   hand-wave      kcgmm synth hand --motion wave (430 frames), kcgmm track --model hand --init (default M-step)
#   hand-paper     the same frames, --m-step paper (eq. 16 + the gradient ascent of eq. 17-26), first 120 frames
#   body-cs        data/capture-sample carved at 2 cm (40 frames), kcgmm track --model body
#                  --init init_joints.json (joints only: calibration, joint limits on)
#   body-cs-auto   the same frames without --init (automatic initialisation)
# KCGMM=path overrides ./build/bin/kcgmm. Takes about a minute on 2 loaded cores.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
usage() { echo "usage: $0 --save DIR | --compare DIR" >&2; exit 2; }
[[ $# -eq 2 ]] || usage
MODE=$1
REF=$2
case "$MODE" in --save|--compare) ;; *) usage ;; esac
[[ -x $K ]] || { echo "$K not found: build kcgmm-cli first" >&2; exit 1; }
command -v jq >/dev/null || { echo "jq is needed (scripts/install-deps.sh)" >&2; exit 1; }

IN=$REF/inputs
mkdir -p "$IN"
if [[ ! -d $IN/hand/frames ]]; then
  "$K" synth hand --motion wave --out "$IN/hand" >/dev/null
fi
if [[ ! -d $IN/cs/frames ]]; then
  "$K" carve --cameras data/capture-sample/cameras.json --silhouettes data/capture-sample/silhouettes \
    --voxel-size 0.02 --out "$IN/cs/frames" >/dev/null
fi

if [[ $MODE == --save ]]; then OUT=$REF/poses; else OUT=$(mktemp -d); trap 'rm -rf "$OUT"' EXIT; fi
mkdir -p "$OUT"
run() {  # name, track arguments...
  local name=$1
  shift
  "$K" track --quiet --force --out "$OUT/$name.jsonl" "$@"
}
run hand-wave --model hand --frames "$IN/hand/frames" --init "$IN/hand/init.json"
run hand-paper --model hand --frames "$IN/hand/frames" --init "$IN/hand/init.json" --m-step paper --count 120
run body-cs --model body --frames "$IN/cs/frames" --init data/capture-sample/init_joints.json
run body-cs-auto --model body --frames "$IN/cs/frames"

strip() { jq -c 'walk(if type == "object" then del(.seconds) else . end)' "$1"; }
[[ $MODE == --save ]] && { echo "reference poses saved in $REF/poses"; exit 0; }
status=0
for f in "$OUT"/*.jsonl; do
  name=$(basename "$f")
  if cmp -s <(strip "$REF/poses/$name") <(strip "$f"); then
    echo "identical  $name ($(wc -l <"$f") records)"
  else
    echo "DIFFERENT  $name: first differing record $(diff <(strip "$REF/poses/$name") <(strip "$f") | head -1)"
    status=1
  fi
done
exit $status
