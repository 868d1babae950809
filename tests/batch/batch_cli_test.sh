#!/usr/bin/env bash
# `kcgmm batch` end to end on a 2-sequence manifest over the shared capture
# sample (silhouettes carved, body tracked from frame 0's joints, evaluated):
#   1. killed with SIGKILL in the middle of the second sequence, then resumed:
#      the finished sequence is skipped and its files keep their hashes, the cut
#      one resumes after its last complete frame: the frames it had keep their
#      bytes, it completes, and its poses equal an uninterrupted run's (apart
#      from the seconds each frame took); --force runs a finished one again;
#   2. --merge: summary.csv and a self-contained summary.html;
#   3. a sequence that fails is recorded and the others go on (exit 1), with
#      --jobs 2 giving the same poses as --jobs 1;
#   4. a sequence locked by another batch is left alone;
#   5. a bad manifest is refused with its line named before anything runs (exit 2).
# Usage: batch_cli_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$(realpath "$1")
S=$PWD/data/capture-sample
T=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill -9 $pid 2>/dev/null; [[ -n ${KEEP:-} ]] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# shellcheck source=kill_midway.sh
. "$(dirname "$0")/kill_midway.sh"
# The poses without the fields that differ between runs: the timing, and the
# frame's path (each run carves into its own folder).
poses_without_time() { sed -E -e 's/"seconds": ?[^,]*,//' -e 's/"source": ?"[^"]*"//' "$1"; }
# Only the timing removed, and the output folder $2 of the frames' paths named $3.
poses_without_seconds() { sed -E -e 's/"seconds": ?[^,]*,//' -e "s#$2/#$3/#g" "$1"; }

# The second sequence runs 200 EM iterations on every frame (both tolerances
# 0: the parameter test, on with the measured widths, would stop it in a few),
# so that it is still running when it is killed.
cat > "$T/m.csv" <<CSV
name,model,cameras,silhouettes,init,truth,count,tolerance,parameter-tolerance,max-iterations
first,body,$S/cameras.json,$S/silhouettes,$S/init_joints.json,$S/truth.jsonl,8,,,
second,body,$S/cameras.json,$S/silhouettes,$S/init_joints.json,$S/truth.jsonl,30,0,0,200
CSV

# 1. Kill in the middle of "second", resume.
"$K" batch --manifest "$T/m.csv" --out "$T/out" --jobs 1 --threads 1 2> "$T/run1.txt" &
pid=$!
kill_midway $pid "$T/out/second/poses.jsonl" "$T/run1.txt"
cut=$(lines "$T/out/second/poses.jsonl")
echo "killed with SIGKILL after $cut of 30 frames of 'second'"
[[ $cut -ge 1 && $cut -lt 30 ]] || fail "not killed mid-sequence ($cut frames)"
grep -q '"status": "done"' "$T/out/first/status.json" || fail "first not done before the kill"
[[ ! -e $T/out/second/status.json ]] || fail "the cut sequence has a completion marker"
# Every file of the finished sequence (poses, eval, marker, log, carved frames).
(cd "$T/out/first" && find . -type f -print0 | sort -z | xargs -0 sha256sum) > "$T/first.sha256"
head -n "$cut" "$T/out/second/poses.jsonl" > "$T/second-cut.jsonl"  # its complete lines (a torn one may follow)
[[ $(wc -l < "$T/first.sha256") -gt 40 ]] || fail "expected the carved frames among first's files"

"$K" batch --manifest "$T/m.csv" --out "$T/out" --jobs 1 --threads 1 2> "$T/run2.txt" || fail "resume: $(cat "$T/run2.txt")"
grep -q "first skipped (done before)" "$T/run2.txt" || fail "first not skipped: $(cat "$T/run2.txt")"
grep -q "second done: 30 frames" "$T/run2.txt" || fail "second not completed: $(cat "$T/run2.txt")"
grep -q "second resumed after $cut frames" "$T/run2.txt" || fail "second did not resume after its $cut frames: $(cat "$T/run2.txt")"
/usr/bin/python3 -c '
import json, sys
frames = [json.loads(l)["frame"] for l in open(sys.argv[1])]
assert frames == list(range(30)), frames' "$T/out/second/poses.jsonl" || fail "resumed poses are not frames 0..29 once each"
(cd "$T/out/first" && sha256sum -c --quiet "$T/first.sha256") || fail "a finished sequence's files changed"
cmp "$T/second-cut.jsonl" <(head -n "$cut" "$T/out/second/poses.jsonl") || fail "the frames tracked before the kill changed"
grep -q "\"resumed_frames\": $cut," "$T/out/second/status.json" || fail "status.json does not say $cut resumed frames: $(cat "$T/out/second/status.json")"
[[ $(lines "$T/out/second/poses.jsonl") == 30 ]] || fail "second has $(lines "$T/out/second/poses.jsonl") pose lines, not 30"
grep -q '"status": "done"' "$T/out/second/status.json" || fail "second not marked done"
start=$(date +%s.%N)
"$K" batch --manifest "$T/m.csv" --out "$T/out" -q || fail "third run"
echo "resumed: first skipped with its $(wc -l < "$T/first.sha256") files' hashes unchanged, second resumed after its $cut frames (their bytes unchanged) and done; a run with both done took $(awk "BEGIN {printf \"%.2f\", $(date +%s.%N) - $start}") s"

# 2. Merge.
"$K" batch --manifest "$T/m.csv" --out "$T/out" --merge 2> "$T/merge.txt" || fail "merge: $(cat "$T/merge.txt")"
/usr/bin/python3 - "$T/out" <<'PY' || fail "summary"
import csv, sys, re
out = sys.argv[1]
rows = list(csv.DictReader(open(out + "/summary.csv")))
assert [r["name"] for r in rows] == ["first", "second"], rows
assert [r["status"] for r in rows] == ["done", "done"], rows
assert [int(r["frames"]) for r in rows] == [8, 30], rows
for r in rows:
    mean, rel, p95 = float(r["joint_mean_m"]), float(r["relative_mean_m"]), float(r["joint_p95_m"])
    assert 0 < mean < 0.10 and 0 < rel < 0.12 and p95 >= mean, r
    assert int(r["lost_frames"]) == 0 and float(r["fps"]) > 0, r
    print(f"summary.csv {r['name']}: {r['frames']} frames, mean {100*mean:.2f} cm, relative {100*rel:.2f} cm, lost {r['lost_frames']}")
html = open(out + "/summary.html").read()
assert html.count("<svg") == 2 and "mean joint error per frame" in html, "no plot per sequence"
assert not re.search(r"(src|href)=\"(https?:)?//", html), "the page loads something from outside"
PY

# 3. A failing sequence is recorded, the others run; --jobs 2 gives the same poses.
echo '{"joints": ' > "$T/broken.json"
sed -n 1,3p "$T/m.csv" > "$T/m2.csv"
echo "broken,body,$S/cameras.json,$S/silhouettes,$T/broken.json,,8,,," >> "$T/m2.csv"
set +e
"$K" batch --manifest "$T/m2.csv" --out "$T/out2" --jobs 2 --threads 2 2> "$T/run3.txt"
rc=$?
set -e
[[ $rc == 1 ]] || fail "exit code $rc with a failed sequence (expected 1): $(cat "$T/run3.txt")"
grep -q "broken FAILED: $T/broken.json" "$T/run3.txt" || fail "the failure does not name the file: $(cat "$T/run3.txt")"
grep -q '"status": "failed"' "$T/out2/broken/status.json" || fail "failure not recorded"
cmp <(poses_without_time "$T/out/first/poses.jsonl") <(poses_without_time "$T/out2/first/poses.jsonl") ||
  fail "--jobs 2 gave other poses than --jobs 1"
# out2's second ran uninterrupted: the resumed one's records are the same, every field but "seconds".
cmp <(poses_without_seconds "$T/out/second/poses.jsonl" "$T/out" X) <(poses_without_seconds "$T/out2/second/poses.jsonl" "$T/out2" X) ||
  fail "the resumed poses differ from an uninterrupted run's"
echo "resumed poses equal an uninterrupted run's records apart from \"seconds\" ($(lines "$T/out2/second/poses.jsonl") frames)"
if "$K" batch --manifest "$T/m2.csv" --out "$T/out2" --merge -q; then fail "merge with a failed sequence exited 0"; fi
grep -q '^broken,failed,0,.*broken.json' "$T/out2/summary.csv" || fail "summary row of the failure: $(cat "$T/out2/summary.csv")"

# A sequence another batch is running (it holds the sequence's lock) is left alone.
mkdir -p "$T/out4/second"
exec 9> "$T/out4/second/.lock"
flock -n 9 || fail "cannot take the lock"
set +e
"$K" batch --manifest "$T/m.csv" --out "$T/out4" --threads 1 2> "$T/run4.txt"
rc=$?
set -e
exec 9>&-
[[ $rc == 1 ]] || fail "exit $rc with a locked sequence (expected 1)"
grep -q "second FAILED: being run by another kcgmm batch" "$T/run4.txt" || fail "lock: $(cat "$T/run4.txt")"
grep -q "first done: 8 frames" "$T/run4.txt" || fail "the unlocked sequence did not run"
[[ ! -e $T/out4/second/status.json && ! -e $T/out4/second/poses.jsonl ]] || fail "wrote into a locked sequence"
# --force: a finished sequence runs again from its first frame.
head -n 2 "$T/m.csv" > "$T/first.csv"
"$K" batch --manifest "$T/first.csv" --out "$T/out4" --threads 1 2> "$T/run5.txt" || fail "rerun: $(cat "$T/run5.txt")"
grep -q "first skipped (done before)" "$T/run5.txt" || fail "not skipped without --force: $(cat "$T/run5.txt")"
"$K" batch --manifest "$T/first.csv" --out "$T/out4" --threads 1 --force 2> "$T/run5.txt" || fail "--force: $(cat "$T/run5.txt")"
grep -q "first done: 8 frames" "$T/run5.txt" || fail "--force did not run the finished sequence again: $(cat "$T/run5.txt")"
[[ $(lines "$T/out4/first/poses.jsonl") == 8 ]] || fail "--force left $(lines "$T/out4/first/poses.jsonl") pose lines"
if "$K" batch --manifest "$T/first.csv" --out "$T/out4" --merge --force 2> "$T/err.txt"; then fail "--merge --force accepted"; fi

# 5. Bad manifests: refused before anything runs, exit 2, line named.
cp "$T/m.csv" "$T/dup.csv"
sed -n 2p "$T/m.csv" >> "$T/dup.csv"
set +e
"$K" batch --manifest "$T/dup.csv" --out "$T/never" 2> "$T/err.txt"
rc=$?
set -e
[[ $rc == 2 ]] || fail "duplicate name: exit $rc (expected 2)"
grep -q "dup.csv:4: duplicate name 'first' (first on line 2)" "$T/err.txt" || fail "duplicate: $(cat "$T/err.txt")"
[[ ! -e $T/never ]] || fail "a refused manifest made its output folder"
sed 's/^second,body/second,octopus/' "$T/m.csv" > "$T/model.csv"
if "$K" batch --manifest "$T/model.csv" --out "$T/never" 2> "$T/err.txt"; then fail "accepted an unknown model"; fi
grep -q "model.csv:3: unknown model 'octopus'" "$T/err.txt" || fail "unknown model: $(cat "$T/err.txt")"
echo "batch CLI: all checks passed"
