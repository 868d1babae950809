#!/usr/bin/env bash
# EM variants on the body clips (issue 14 item 1): for each variant, every
# clip tracked from frame 0's joints with the variant's options, evaluated
# against truth; prints mean joint error (cm), truth-lost frames, EM steps and
# E-steps per frame (the E-step count is the cost: an EM step is one E-step,
# a SQUAREM jump tried is one more) and frames/s.
#
#   bash scripts/em-variants.sh DIR [--threads N] [--clips "walk run ..."] [--variants "NAME=ARGS;..."]
#
# DIR: the clip folders of `bash scripts/body-accuracy.sh --prepare-only --out DIR`
# (DIR/<clip>/frames, init.json, truth.jsonl). Default variants: the default
# options (motion prediction on), the paper's start (prediction off), SQUAREM
# with and without prediction, the parameter test. Joints are scored in the
# model's convention (--joint-convention model), as docs/measurements.md's tables of
# this comparison are: the convention moves reported joints only, not the fit.
# One thread by default so that a loaded machine's spin-waits do not distort
# frames/s; compare frames/s only within one run on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: em-variants.sh DIR [--threads N] [--clips LIST] [--variants LIST]}
shift
threads=1
clips="walk run kick cmu131 cmu01"
variants="default=;no-prediction=--motion-prediction 0;squarem=--acceleration squarem;squarem-no-prediction=--acceleration squarem --motion-prediction 0;parameter-0.05=--parameter-tolerance 0.05"
while [ $# -gt 0 ]; do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    --clips) clips=$2; shift 2 ;;
    --variants) variants=$2; shift 2 ;;
    *) echo "em-variants.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
kcgmm=${KCGMM:-build/bin/kcgmm}
[ -x "$kcgmm" ] || { echo "em-variants.sh: no $kcgmm (bash scripts/build.sh)" >&2; exit 2; }
echo "| variant | clip | mean cm | lost | EM steps/frame | E-steps/frame | frames/s |"
echo "|---|---|---|---|---|---|---|"
IFS=';' read -ra list <<< "$variants"
for v in "${list[@]}"; do
  name=${v%%=*}
  args=${v#*=}
  out="$dir/em-variants/$name"
  mkdir -p "$out"
  for c in $clips; do
    d="$dir/$c"
    [ -d "$d/frames" ] || { echo "em-variants.sh: no $d/frames (body-accuracy.sh --prepare-only --out $dir)" >&2; exit 2; }
    # shellcheck disable=SC2086
    "$kcgmm" track --model body --frames "$d/frames" --init "$d/init.json" --out "$out/$c.jsonl" --force \
      --joint-convention model --threads "$threads" $args > "$out/$c.log" 2>&1
    "$kcgmm" eval --truth "$d/truth.jsonl" --poses "$out/$c.jsonl" > "$out/$c.eval"
    summary=$(grep -o "mean [0-9.]* iterations ([0-9.]* E-steps).*frames/s)" "$out/$c.log" | tail -1)
    steps=$(sed -E 's/^mean ([0-9.]+) iterations \(([0-9.]+) E-steps\).*\(([0-9.]+) frames\/s\)$/\1 | \2 | \3/' <<< "$summary")
    mean=$(awk '/^joint error \(cm\)/{print $4}' "$out/$c.eval")
    lost=$(grep -o "lost frames[^:]*: [0-9]*" "$out/$c.eval" | grep -o "[0-9]*$")
    echo "| $name | $c | $mean | $lost | $steps |"
  done
done
