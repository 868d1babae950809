#!/usr/bin/env bash
# `kcgmm batch` sharded by GNU parallel, as docs/batch.md shows: 3 jobs, each
# `--shard $(({#}-1))/3` (parallel's 1-based job number to the 0-based shard),
# over 3 short sequences of the capture sample; then --merge. Checks that every
# sequence ran exactly once, in the shard that owns it, and the merged table.
# Skipped (CTest code 77) when GNU parallel is not installed.
# Usage: batch_parallel_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$(realpath "$1")
command -v parallel > /dev/null || { echo "GNU parallel not installed: skipped"; exit 77; }
S=$PWD/data/capture-sample
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

{
  echo "name,model,cameras,silhouettes,init,truth,first,count"
  for k in 0 1 2; do echo "part$k,body,$S/cameras.json,$S/silhouettes,$S/init_joints.json,$S/truth.jsonl,0,$((4 + k))"; done
} > "$T/m.csv"
parallel --will-cite --jobs 3 --joblog "$T/joblog" \
  "$K" batch --manifest "$T/m.csv" --out "$T/out" --threads 1 --shard '$(({#}-1))/3' ::: 1 2 3 2> "$T/log.txt" ||
  fail "parallel: $(cat "$T/log.txt")"
for k in 0 1 2; do
  grep -q "batch: shard $k/3: 1 sequences, 1 done" "$T/log.txt" || fail "shard $k/3 did not run its one sequence: $(cat "$T/log.txt")"
  grep -q "part$k done: $((4 + k)) frames" "$T/log.txt" || fail "part$k not tracked once"
done
[[ $(grep -c " done: " "$T/log.txt") == 3 ]] || fail "a sequence ran twice: $(cat "$T/log.txt")"
"$K" batch --manifest "$T/m.csv" --out "$T/out" --merge -q || fail "merge"
/usr/bin/python3 - "$T/out/summary.csv" <<'PY' || fail "summary"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [(r["name"], r["status"], int(r["frames"])) for r in rows] == [("part0", "done", 4), ("part1", "done", 5), ("part2", "done", 6)], rows
assert all(0 < float(r["joint_mean_m"]) < 0.10 for r in rows), rows
PY
awk 'NR > 1 {print "parallel job", $1, "exit", $7, "runtime", $4 " s"}' "$T/joblog"
echo "batch with GNU parallel: all checks passed"
