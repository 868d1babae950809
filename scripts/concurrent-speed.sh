#!/usr/bin/env bash
# Body tracking with several kcgmm processes at once (GNU parallel, a Slurm
# node shared by array tasks, ctest -j): N copies of `kcgmm track` of the same
# clip started together, default options (every process uses all its threads),
# for N in COUNTS; prints the wall time until the last one ends, best of RUNS,
# and checks that every copy wrote the same poses (apart from "seconds") as a
# run alone. The clip is scripts/body-accuracy.sh's (made once in DIR).
#
#   bash scripts/concurrent-speed.sh [--out DIR] [--clip walk] [--counts "1 2 4"] [--runs 3]
#
# KCGMM=path/to/kcgmm compares another build.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${KCGMM:-./build/bin/kcgmm}
OUT=${TMPDIR:-/tmp}/kcgmm-concurrent-speed
CLIP=walk
COUNTS="1 2 4"
RUNS=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift ;;
    --clip) CLIP="$2"; shift ;;
    --counts) COUNTS="$2"; shift ;;
    --runs) RUNS="$2"; shift ;;
    *) echo "usage: $0 [--out DIR] [--clip walk] [--counts \"1 2 4\"] [--runs 3]" >&2; exit 2 ;;
  esac
  shift
done
PY=/usr/bin/python3
D="$OUT/$CLIP"
if [[ ! -d "$D/frames" ]]; then
  KCGMM="$K" bash scripts/body-accuracy.sh --prepare-only --clips "$CLIP" --out "$OUT" > /dev/null
fi
track() { "$K" track --model body --frames "$D/frames" --init "$D/init.json" --force -q --out "$1"; }
strip() { "$PY" -c 'import json,sys
for l in open(sys.argv[1]):
    r = json.loads(l); r.pop("seconds", None); print(json.dumps(r, sort_keys=True))' "$1"; }
track "$OUT/alone.jsonl"
strip "$OUT/alone.jsonl" > "$OUT/alone.stripped"
echo "| processes at once | wall s (best of $RUNS) | poses as alone |"
echo "|---|---|---|"
for n in $COUNTS; do
  best=""
  for _ in $(seq "$RUNS"); do
    start=$(date +%s.%N)
    for i in $(seq "$n"); do track "$OUT/copy-$i.jsonl" & done
    wait
    t=$(echo "$(date +%s.%N) - $start" | bc)
    if [[ -z $best ]] || (( $(echo "$t < $best" | bc) )); then best=$t; fi
  done
  same=yes
  for i in $(seq "$n"); do
    strip "$OUT/copy-$i.jsonl" | cmp -s - "$OUT/alone.stripped" || same=no
  done
  printf "| %s | %.2f | %s |\n" "$n" "$best" "$same"
done
