#!/usr/bin/env bash
# `kcgmm batch` sharded by GNU parallel, as docs/batch.md shows: 3 jobs, each
# `--shard $(({#}-1))/3` (parallel's 1-based job number to the 0-based shard),
# over 3 short sequences of the capture sample and a hand sequence of voxel
# frames; then --merge. Checks that every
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

# Three body sequences carved from silhouettes and one hand sequence of voxel
# frames (synthesised here): shard 0 gets part0 and hand.
"$K" synth hand --out "$T/hand" --count 6 -q
{
  echo "name,model,cameras,silhouettes,frames,init,truth,first,count"
  for k in 0 1 2; do echo "part$k,body,$S/cameras.json,$S/silhouettes,,$S/init_joints.json,$S/truth.jsonl,0,$((4 + k))"; done
  echo "hand,hand,,,$T/hand/frames,$T/hand/init.json,$T/hand/truth.jsonl,,"
} > "$T/m.csv"
parallel --will-cite --jobs 3 --joblog "$T/joblog" \
  "$K" batch --manifest "$T/m.csv" --out "$T/out" --threads 1 --shard '$(({#}-1))/3' ::: 1 2 3 2> "$T/log.txt" ||
  fail "parallel: $(cat "$T/log.txt")"
grep -q "batch: shard 0/3: 2 sequences, 2 done" "$T/log.txt" || fail "shard 0/3 did not run its two sequences: $(cat "$T/log.txt")"
for k in 1 2; do
  grep -q "batch: shard $k/3: 1 sequences, 1 done" "$T/log.txt" || fail "shard $k/3 did not run its one sequence: $(cat "$T/log.txt")"
done
for k in 0 1 2; do grep -q "part$k done: $((4 + k)) frames" "$T/log.txt" || fail "part$k not tracked"; done
grep -q "hand done: 6 frames" "$T/log.txt" || fail "hand not tracked"
[[ $(grep -c " done: " "$T/log.txt") == 4 ]] || fail "a sequence ran twice: $(cat "$T/log.txt")"
"$K" batch --manifest "$T/m.csv" --out "$T/out" --merge -q || fail "merge"
"$K" eval --truth "$T/hand/truth.jsonl" --poses "$T/out/hand/poses.jsonl" --json > "$T/hand-eval.json"
/usr/bin/python3 - "$T/out/summary.csv" "$T/hand-eval.json" <<'PY' || fail "summary"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
hand = json.load(open(sys.argv[2]))
assert [(r["name"], r["status"], int(r["frames"])) for r in rows] == [
    ("part0", "done", 4), ("part1", "done", 5), ("part2", "done", 6), ("hand", "done", 6)], rows
assert all(0 < float(r["joint_mean_m"]) < 0.10 for r in rows[:3]), rows
# The hand row as kcgmm eval gives it (the hand has no pelvis: no relative error). Its
# 6 synthetic frames span the whole wave, too fast to follow every finger: ~1 cm.
assert abs(float(rows[3]["joint_mean_m"]) - hand["joint_error"]["mean"]) < 1e-6, (rows[3], hand["joint_error"])
assert rows[3]["relative_mean_m"] == "" and int(rows[3]["lost_frames"]) == hand["lost_frames"], rows[3]
PY
awk 'NR > 1 {print "parallel job", $1, "exit", $7, "runtime", $4 " s"}' "$T/joblog"
echo "batch with GNU parallel: all checks passed"
