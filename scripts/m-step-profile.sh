#!/usr/bin/env bash
# Instruction counts and peak memory of the M-steps (issue 10 item 5, the EM
# workspace; docs/performance.md "The EM workspace"). Counts are exact under
# callgrind, so a loaded machine does not matter; run it with the build before
# and after a change and compare.
#
#   bash scripts/m-step-profile.sh KCGMM WALK_DIR [OUT_DIR]
#
# KCGMM: a kcgmm binary; WALK_DIR: a body clip with frames/ and init.json
# (bash scripts/body-accuracy.sh --prepare-only --clips walk --out DIR gives DIR/walk).
# Prints, in millions of instructions (inclusive):
#   1. the walk's first 20 frames, default M-step, one thread: track(), fit, E-step, M-step,
#      and the M-step's heap allocations;
#   2. the walk's first 5 frames, --m-step paper: the paper M-step and its eq. 16 solves;
#   3. kcgmm bench em at K = 1024 (N = 20 000, 5 iterations), both M-steps: the M-step, eq. 16;
#   4. peak RSS (/usr/bin/time -v) of kcgmm bench em at K = 1024, N = 200 000, 3 iterations.
# Takes about 15 minutes (valgrind).
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 KCGMM WALK_DIR [OUT_DIR]" >&2; exit 2; }
K=$1
WALK=$2
OUT=${3:-$(mktemp -d /tmp/kcgmm-mstep.XXXXXX)}
mkdir -p "$OUT"
command -v valgrind >/dev/null || { echo "valgrind is needed" >&2; exit 1; }

# inclusive NAME FILE: the inclusive Ir of the first function matching NAME, in millions.
inclusive() {
  callgrind_annotate --inclusive=yes --threshold=100 "$2" 2>/dev/null | grep -E "$1" | head -1 |
    awk '{gsub(",", "", $1); printf "%.1f", $1 / 1e6}'
}
# calls_from CALLER CALLEE FILE: how many times CALLER called functions matching CALLEE.
calls_from() {
  callgrind_annotate --inclusive=yes --tree=calling "$3" 2>/dev/null |
    awk -v caller="$1" -v callee="$2" '/\*  / {inside = ($0 ~ caller)} inside && /^ .*>/ && $0 ~ callee {
      match($0, /\(([0-9,]+)x\)/); n = substr($0, RSTART + 1, RLENGTH - 3); gsub(",", "", n); total += n }
      END {print total + 0}'
}

track() {  # name, extra track arguments...
  local name=$1
  shift
  valgrind --tool=callgrind --callgrind-out-file="$OUT/$name.out" "$K" track --model body --frames "$WALK/frames" \
    --init "$WALK/init.json" --out "$OUT/$name.jsonl" --force --quiet --threads 1 "$@" >"$OUT/$name.log" 2>&1
}

track walk-default --count 20
f=$OUT/walk-default.out
echo "1. walk, 20 frames, default M-step: track() $(inclusive 'kcgmm::track\(' "$f") M, fit $(inclusive 'kcgmm::fit\(' "$f") M," \
  "E-step $(inclusive 'kcgmm::e_step\(' "$f") M, M-step $(inclusive 'kcgmm::gauss_newton_m_step\(' "$f") M;" \
  "M-step heap allocations: $(calls_from 'kcgmm::gauss_newton_m_step\(' 'malloc.c:malloc|operator new' "$f")"

track walk-paper --count 5 --m-step paper
f=$OUT/walk-paper.out
echo "2. walk, 5 frames, paper M-step: M-step $(inclusive 'kcgmm::paper_m_step\(' "$f") M, eq. 16 $(inclusive 'kcgmm::solve_means\(' "$f") M"

for m in default paper; do
  valgrind --tool=callgrind --callgrind-out-file="$OUT/bench-$m.out" "$K" bench em --points 20000 --components 1024 \
    --iterations 5 --threads 1 --m-step $m >"$OUT/bench-$m.log" 2>&1
  f=$OUT/bench-$m.out
  if [[ $m == default ]]; then
    echo "3. bench K=1024, default M-step (5 calls): $(inclusive 'kcgmm::gauss_newton_m_step\(' "$f") M"
  else
    echo "3. bench K=1024, paper M-step (5 calls): $(inclusive 'kcgmm::paper_m_step\(' "$f") M, eq. 16 $(inclusive 'kcgmm::solve_means\(' "$f") M"
  fi
done

for m in default paper; do
  /usr/bin/time -v "$K" bench em --points 200000 --components 1024 --iterations 3 --threads 1 --m-step $m \
    >"$OUT/rss-$m.log" 2>"$OUT/rss-$m.time"
  echo "4. bench K=1024 N=200000, $m M-step: peak RSS $(awk -F': ' '/Maximum resident/ {print $2}' "$OUT/rss-$m.time") kB"
done
echo "(callgrind files in $OUT)"
