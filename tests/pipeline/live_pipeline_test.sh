#!/usr/bin/env bash
# `kcgmm pipeline` frame by frame in memory (the default) against the staged
# run (--staged: silhouettes, carve, track over the whole sequence through
# files): from the synthetic rig's colour images (6 frames of the Bandai walk),
# from an init file and automatically initialised with the recovery search's
# look-ahead, threaded (2 workers, depth 1; and the default) and --serial:
# poses.jsonl identical apart from the "seconds" fields ("source" names the
# frame in each run's own folder). EM is capped at 15 iterations a frame to keep
# the test short (the same cap in every run). Also: no frame files by default,
# the staged run's files byte for byte with --keep-frames; --stream
# udp://127.0.0.1:PORT delivers every line of poses.jsonl as one datagram; the background subtraction's
# options (--chroma-threshold, ...) do what `kcgmm silhouettes` does with them;
# --timing has one sane line per frame; the mask opening opens noisy images only; --max-points subsamples alike in both routes; --staged --force over a
# longer earlier run tracks this run's frames only; a bad --stream URL fails before anything is written.
# Usage: live_pipeline_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
CLIP=data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh

"$K" synth body --motion $CLIP --out "$T/walk" --count 6 -q
W=$T/walk
common=(--cameras "$W/cameras.json" --images "$W/images" --background "$W/background" --max-iterations 15 -q)

# Poses files equal apart from "seconds" (anywhere in a record).
same_poses() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
import os
def strip(v, run):
    # "seconds" differ; "source" names the frame inside each run's own folder.
    if isinstance(v, dict):
        return {k: (os.path.relpath(x, run) if k == "source" else strip(x, run)) for k, x in v.items() if k != "seconds"}
    if isinstance(v, list): return [strip(x, run) for x in v]
    return v
a, b = ([strip(json.loads(l), os.path.dirname(p)) for l in open(p)] for p in sys.argv[1:3])
assert len(a) == len(b) == 6, (len(a), len(b))
for i, (x, y) in enumerate(zip(a, b)):
    assert x == y, f"frame {i} differs: " + str([k for k in x if x.get(k) != y.get(k)])
PY
}

for init in file auto; do
  args=("${common[@]}")
  [[ $init == file ]] && args+=(--init "$W/init.json") || args+=(--recovery)
  "$K" pipeline "${args[@]}" --staged --out "$T/staged-$init"
  "$K" pipeline "${args[@]}" --workers 2 --depth 1 --out "$T/live-$init"
  same_poses "$T/staged-$init/poses.jsonl" "$T/live-$init/poses.jsonl" || fail "pipelined run ($init init) differs from the staged run"
  [[ ! -e "$T/live-$init/frames" && ! -e "$T/live-$init/silhouettes" ]] || fail "frames written without --keep-frames"
done
"$K" pipeline "${common[@]}" --init "$W/init.json" --serial --out "$T/serial"
same_poses "$T/staged-file/poses.jsonl" "$T/serial/poses.jsonl" || fail "serial run differs from the staged run"
# --max-points: the carved frames subsampled alike by both routes (and so not the full fit).
"$K" pipeline "${common[@]}" --init "$W/init.json" --max-points 1500 --staged --out "$T/staged-few"
"$K" pipeline "${common[@]}" --init "$W/init.json" --max-points 1500 --workers 2 --out "$T/live-few"
same_poses "$T/staged-few/poses.jsonl" "$T/live-few/poses.jsonl" || fail "--max-points: pipelined run differs from staged"
! same_poses "$T/staged-file/poses.jsonl" "$T/live-few/poses.jsonl" 2>/dev/null || fail "--max-points 1500 changed nothing"

# --keep-frames, --stream and --timing (the default threads): a receiver on a
# free port collects the datagrams.
/usr/bin/python3 - "$T/port" "$T/received" <<'PY' &
import socket, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 0))
open(sys.argv[1] + ".tmp", "w").write(str(s.getsockname()[1]))
import os; os.rename(sys.argv[1] + ".tmp", sys.argv[1])
s.settimeout(60)
with open(sys.argv[2], "w") as out:
    for _ in range(6):
        out.write(s.recv(65535).decode() + "\n")
PY
receiver=$!
for _ in $(seq 100); do [[ -s "$T/port" ]] && break; sleep 0.1; done
port=$(cat "$T/port")
"$K" pipeline "${common[@]}" --init "$W/init.json" --keep-frames --stream "udp://127.0.0.1:$port" \
  --timing "$T/timing.jsonl" --out "$T/keep"
wait $receiver || fail "the receiver did not get 6 datagrams"
cmp -s "$T/received" "$T/keep/poses.jsonl" || fail "the datagrams are not the lines of poses.jsonl"
same_poses "$T/staged-file/poses.jsonl" "$T/keep/poses.jsonl" || fail "--keep-frames run differs"
diff -r "$T/staged-file/frames" "$T/keep/frames" > /dev/null || fail "--keep-frames binvox files differ from the staged run's"
diff -r "$T/staged-file/silhouettes" "$T/keep/silhouettes" > /dev/null || fail "--keep-frames masks differ from the staged run's"
/usr/bin/python3 - "$T/timing.jsonl" <<'PY' || fail "timing file"
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert [r["frame"] for r in rows] == list(range(6)), [r["frame"] for r in rows]
for r in rows:
    assert all(math.isfinite(v) and v >= 0 for k, v in r.items() if k.endswith("_ms")), r
    assert r["read_start_ms"] <= r["ready_ms"] <= r["loaded_ms"] <= r["written_ms"], r
    assert r["decode_ms"] > 0 and r["segment_ms"] > 0 and r["carve_ms"] > 0 and r["write_ms"] > 0, r
    assert abs(r["latency_ms"] - (r["written_ms"] - r["read_start_ms"])) < 0.01, r
print(f"latency per frame {min(r['latency_ms'] for r in rows):.1f}-{max(r['latency_ms'] for r in rows):.1f} ms (loaded machine)")
PY

# A folder an earlier, longer run wrote (a 7th frame's hull and masks, a report):
# --staged --force carves and tracks this run's 6 frames only, and removes the rest.
cp -r "$T/staged-file" "$T/again"
cp "$T/again/frames/000005.binvox" "$T/again/frames/000006.binvox"
for camera in "$T/again/silhouettes"/*/; do cp "$camera/000005.png" "$camera/000006.png"; done
echo "<html>an earlier run's report</html>" > "$T/again/report.html"
"$K" pipeline "${common[@]}" --init "$W/init.json" --staged --force --out "$T/again"
same_poses "$T/staged-file/poses.jsonl" "$T/again/poses.jsonl" || fail "--staged --force over a longer run's frames"
[[ ! -e "$T/again/frames/000006.binvox" ]] || fail "an earlier run's hull was left in frames/"
! ls "$T/again/silhouettes"/*/000006.png > /dev/null 2>&1 || fail "an earlier run's masks were left in silhouettes/"
[[ ! -e "$T/again/report.html" ]] || fail "an earlier run's report was left beside this run's poses"

# The background subtraction's options reach the pipeline: masks `kcgmm silhouettes` makes with a
# threshold, tracked with --silhouettes, give the poses `pipeline --images` gives with it (and the
# threshold changes the hulls); with --silhouettes they are refused (they would change nothing).
"$K" silhouettes --images "$W/images" --background "$W/background" --chroma-threshold 0.5 --open-radius 1 \
  --out "$T/masks-0.5" -q > /dev/null
"$K" pipeline --cameras "$W/cameras.json" --silhouettes "$T/masks-0.5" --max-iterations 15 -q --init "$W/init.json" \
  --staged --out "$T/masks-run"
"$K" pipeline "${common[@]}" --init "$W/init.json" --chroma-threshold 0.5 --open-radius 1 --out "$T/threshold-run"
/usr/bin/python3 - "$T/masks-run/poses.jsonl" "$T/threshold-run/poses.jsonl" "$T/staged-file/poses.jsonl" <<'PY' || fail "--chroma-threshold in the pipeline"
import json, sys
a, b, default = ([json.loads(l) for l in open(p)] for p in sys.argv[1:4])
points = lambda run: [r["points"] for r in run]
assert points(a) == points(b), (points(a), points(b))
assert [r["joints"] for r in a] == [r["joints"] for r in b]
assert points(a) != points(default), "the threshold changed no hull"
PY
if "$K" pipeline --cameras "$W/cameras.json" --silhouettes "$T/masks-0.5" --chroma-threshold 0.2 --out "$T/bad-option" \
  -q 2> "$T/err.txt"; then
  fail "accepted --chroma-threshold with --silhouettes"
fi
grep -q -- "--chroma-threshold is an option of the background subtraction: it needs --images" "$T/err.txt" \
  || fail "silhouette option with --silhouettes: $(cat "$T/err.txt")"
[[ ! -e "$T/bad-option" ]] || fail "left an output folder behind after a refused option"

# The mask opening is decided per image (--open-radius auto): none of the clean rig's images is
# opened; every image of the same rig with sensor noise (uniform ±10 grey levels) is, and both
# routes say so.
"$K" pipeline --cameras "$W/cameras.json" --images "$W/images" --background "$W/background" --max-iterations 5 \
  --init "$W/init.json" --count 2 --out "$T/clean-auto" > "$T/clean.txt" 2>&1
! grep -q "mask opening" "$T/clean.txt" || fail "a clean image was opened: $(grep "mask opening" "$T/clean.txt")"
"$K" synth body --motion $CLIP --out "$T/noisy" --count 2 --noise 10 -q
N=$T/noisy
noisy=(--cameras "$N/cameras.json" --images "$N/images" --background "$N/background" --init "$N/init.json"
       --max-iterations 5)
"$K" pipeline "${noisy[@]}" --out "$T/noisy-live" > "$T/noisy.txt" 2>&1
grep -q "mask opening (--open-radius auto): 8 of 8 images noisy" "$T/noisy.txt" \
  || fail "the noisy images were not all opened: $(cat "$T/noisy.txt")"
"$K" pipeline "${noisy[@]}" --staged --out "$T/noisy-staged" > "$T/noisy.txt" 2>&1
grep -q "8 masks of 4 cameras, .* 8 opened as noisy" "$T/noisy.txt" \
  || fail "the staged route did not open the noisy images: $(cat "$T/noisy.txt")"

# A bad stream URL: one clear error, nothing written.
if "$K" pipeline "${common[@]}" --init "$W/init.json" --stream "tcp://127.0.0.1:9" --out "$T/bad" 2> "$T/err.txt"; then
  fail "accepted a tcp:// stream"
fi
grep -q "unsupported scheme 'tcp'" "$T/err.txt" || fail "bad URL error: $(cat "$T/err.txt")"
[[ ! -e "$T/bad" ]] || fail "left an output folder behind after a bad --stream URL"
echo "live pipeline: all checks passed"
