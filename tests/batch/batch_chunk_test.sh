#!/usr/bin/env bash
# `kcgmm batch --chunk` on the capture sample (40 frames, rendered from the
# Bandai walk, carved once here): chunks of 16 frames overlapping by 6
# ([0,16) from the init joints, [10,26) and [20,40) from the automatic
# initialisation), tracked
#   1. by two shards in two processes at once (what two Slurm array tasks do),
#      the one that completes the last chunk stitching;
#   2. with --jobs 2 in one process, SIGKILLed in the middle of chunk 1 and run
#      again (the chunk resumes): the same records (apart from "seconds");
# and checked: --check lists the chunks, every chunk the same joint convention, the stitched poses hold every frame
# once, in order, their accuracy (eval.json against the truth) within 2 cm of
# one whole run's, a re-run skips everything, a later --merge sees it done; a
# chunk whose left and right are exchanged is relabelled at the stitch.
# Usage: batch_chunk_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$(realpath "$1")
S=$PWD/data/capture-sample
T=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill -9 $pid 2>/dev/null; [[ -n ${KEEP:-} ]] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# shellcheck source=kill_midway.sh
. "$(dirname "$0")/kill_midway.sh"
without_seconds() { sed -E -e 's/"seconds": ?[^,]*,//' "$1"; }

"$K" carve --cameras "$S/cameras.json" --silhouettes "$S/silhouettes" --out "$T/frames" --threads 2 -q > /dev/null
# parameter-tolerance 0: the objective test alone, the slow convergence, so that
# a chunk of 16 frames lasts long enough to be killed in the middle (2.).
cat > "$T/m.csv" <<CSV
name,model,frames,init,truth,parameter-tolerance
sample,body,$T/frames,$S/init_joints.json,$S/truth.jsonl,0
CSV
C="--chunk 16 --overlap 6"

# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" $C --check --shard 1/2 > "$T/check.txt"
grep -q "shard 1/2 takes: sample/chunk-001$" "$T/check.txt" || fail "--check: $(cat "$T/check.txt")"

# 1. Two shards side by side.
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" $C --shard 0/2 --threads 1 2> "$T/shard0.txt" &
p0=$!
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" $C --shard 1/2 --threads 1 2> "$T/shard1.txt" ||
  fail "shard 1/2: $(cat "$T/shard1.txt")"
wait $p0 || fail "shard 0/2: $(cat "$T/shard0.txt")"
cat "$T/shard0.txt" "$T/shard1.txt" | grep -c "sample stitched from 3 chunks" | grep -qx 1 ||
  fail "not stitched exactly once: $(cat "$T/shard0.txt" "$T/shard1.txt")"
grep -q '"chunking": "chunk=16 overlap=6"' "$T/sharded/sample/status.json" || fail "marker: $(cat "$T/sharded/sample/status.json")"

# 2. --jobs 2 in one process, SIGKILLed in the middle of chunk 1 and run again:
# the cut chunk resumes, and the stitched records are the same as the shards'.
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/jobs" $C --jobs 2 --threads 2 2> "$T/jobs1.txt" &
pid=$!
kill_midway $pid "$T/jobs/sample/chunk-001/poses.jsonl" "$T/jobs1.txt"
cut=$(lines "$T/jobs/sample/chunk-001/poses.jsonl")
[[ $cut -ge 1 && $cut -lt 16 && ! -e $T/jobs/sample/status.json ]] || fail "not killed mid-chunk ($cut frames)"
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/jobs" $C --jobs 2 --threads 2 2> "$T/jobs.txt" || fail "--jobs 2: $(cat "$T/jobs.txt")"
grep -q "sample/chunk-001 resumed after $cut frames" "$T/jobs.txt" || fail "chunk 1 did not resume after $cut frames: $(cat "$T/jobs.txt")"
grep -q "sample stitched from 3 chunks" "$T/jobs.txt" || fail "--jobs 2 did not stitch: $(cat "$T/jobs.txt")"
echo "--jobs 2 killed after $cut frames of chunk 1, resumed, stitched"
cmp <(without_seconds "$T/sharded/sample/poses.jsonl") <(without_seconds "$T/jobs/sample/poses.jsonl") ||
  fail "--jobs 2 stitched other records than two shards"

# One whole run for the accuracy it is compared with.
"$K" batch --manifest "$T/m.csv" --out "$T/whole" --threads 2 -q || fail "whole run"

/usr/bin/python3 - "$T" <<'PY' || fail "stitched output"
import json, sys
T = sys.argv[1]
frames = [json.loads(l)["frame"] for l in open(f"{T}/sharded/sample/poses.jsonl")]
assert frames == list(range(40)), frames
def acc(run):
    r = json.load(open(f"{T}/{run}/sample/eval.json"))
    return r["joint_error"]["mean"], r["lost_frames"]
(m, lost), (w, wlost) = acc("sharded"), acc("whole")
print(f"stitched from 3 chunks: 40 frames once each, mean joint error {100*m:.2f} cm, {lost} lost; "
      f"one whole run {100*w:.2f} cm, {wlost} lost")
assert m < w + 0.02 and lost <= wlost + 2, "chunked accuracy too far from the whole run's"
# Every chunk reports its joints in the init's convention, the same offsets
# (measured on the sequence's first frame fitted from the init).
conv = [[l for l in open(f"{T}/sharded/sample/chunk-{k:03d}/log.txt") if l.startswith("joint convention")] for k in range(3)]
assert conv[0] and all(c and c[-1] == conv[0][-1] for c in conv), conv
print("every chunk:", conv[0][-1].strip()[:100], "...")
log = open(f"{T}/sharded/sample/log.txt").read()
assert log.count("overlap frames") == 2, log
print(log.strip())
PY

# A re-run skips every chunk; --merge sees the stitched sequence done.
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" $C 2> "$T/rerun.txt" || fail "re-run: $(cat "$T/rerun.txt")"
[[ $(grep -c "skipped (done before)" "$T/rerun.txt") == 3 ]] || fail "re-run did not skip the 3 chunks: $(cat "$T/rerun.txt")"
! grep -q "stitched" "$T/rerun.txt" || fail "re-run stitched again: $(cat "$T/rerun.txt")"
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" --merge -q || fail "merge"
grep -q "^sample,done,40," "$T/sharded/summary.csv" || fail "summary: $(cat "$T/sharded/summary.csv")"
# A chunk fitted with left and right exchanged (chunk 1's records relabelled by
# hand, as a chunk started facing the other way would label them) is relabelled
# back at the stitch: the stitched joints are the same as before.
/usr/bin/python3 - "$T/sharded/sample" <<'PY'
import json, sys
d = sys.argv[1]
def swap(n): return "right_" + n[5:] if n.startswith("left_") else "left_" + n[6:] if n.startswith("right_") else n
lines = []
for line in open(f"{d}/chunk-001/poses.jsonl"):
    r = json.loads(line)
    for key in ("joints", "segments", "weights", "residuals"):
        if key in r: r[key] = {swap(k): v for k, v in r[key].items()}
    lines.append(json.dumps(r))
open(f"{d}/chunk-001/poses.jsonl", "w").write("\n".join(lines) + "\n")
PY
cp "$T/sharded/sample/poses.jsonl" "$T/before.jsonl"
rm "$T/sharded/sample/status.json"
# shellcheck disable=SC2086
"$K" batch --manifest "$T/m.csv" --out "$T/sharded" $C 2> "$T/swap.txt" || fail "re-stitch: $(cat "$T/swap.txt")"
grep -q "sample stitched from 3 chunks (1 relabelled left/right)" "$T/swap.txt" || fail "not relabelled: $(cat "$T/swap.txt")"
grep -q "chunk 1: .*relabelled left<->right" "$T/sharded/sample/log.txt" || fail "log: $(cat "$T/sharded/sample/log.txt")"
/usr/bin/python3 - "$T/before.jsonl" "$T/sharded/sample/poses.jsonl" <<'PY' || fail "relabelled stitch differs"
import json, sys
a = [json.loads(l) for l in open(sys.argv[1])]
b = [json.loads(l) for l in open(sys.argv[2])]
assert [r["frame"] for r in b] == list(range(40))
assert all(x["joints"] == y["joints"] for x, y in zip(a, b)), "joints changed"
print("a chunk with left and right exchanged: relabelled at the stitch, the stitched joints unchanged")
PY
echo "batch --chunk: all checks passed"
