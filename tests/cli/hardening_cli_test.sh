#!/usr/bin/env bash
# Issue 12's failing inputs through the command line, each re-tried: memory
# bombs, special files as --out, success with nothing done, clobbered poses
# files and --resume, insane numbers, unchecked stdout, duplicate frames, torn
# poses files, poor messages. Every case must exit as stated with a message
# that names the file; nothing here takes more than a few seconds.
# Usage: hardening_cli_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# must_fail NAME PATTERN CMD...: CMD exits non-zero and its stderr matches PATTERN.
must_fail() {
  local name=$1 pattern=$2; shift 2
  if "$@" > "$T/out.txt" 2> "$T/err.txt"; then fail "$name: exit 0 ($*)"; fi
  grep -qE -- "$pattern" "$T/err.txt" || fail "$name: stderr lacks /$pattern/: $(head -c 600 "$T/err.txt")"
  echo "ok: $name -> $(head -c 200 "$T/err.txt" | head -1)"
}
py() { /usr/bin/python3 - "$@"; }

S=$T/seq
"$K" synth hand --out "$S" --count 6 -q
TRACK=(track --frames "$S/frames" --init "$S/init.json" -q)  # --model hand is the default

# --- success with nothing done
must_fail "--first past the end" "past the last frame" "$K" "${TRACK[@]}" --out "$T/p.jsonl" --first 6
must_fail "--first -1" "--first: Value -1 not in range" "$K" "${TRACK[@]}" --out "$T/p.jsonl" --first -1
must_fail "--max-points -1" "--max-points: Value -1 not in range" "$K" "${TRACK[@]}" --out "$T/p.jsonl" --max-points -1
must_fail "--calibrate-widths palm,tail" "--calibrate-widths: 'tail' is not a segment of model 'hand' \\(its segments: palm, " "$K" "${TRACK[@]}" --out "$T/p.jsonl" --calibrate-widths palm,tail
must_fail "--calibrate-widths ," "--calibrate-widths: expected auto, none or segment names" "$K" "${TRACK[@]}" --out "$T/p.jsonl" --calibrate-widths ,
must_fail "--subject-height with --init" "--subject-height sizes the body found without --init; with --init the init's joints size it" "$K" "${TRACK[@]}" --out "$T/p.jsonl" --subject-height 1.7
must_fail "--subject-height 3" "--subject-height: subject_height must be 0 \\(unknown\\) or a body's height, 0.9-2.5 m \\(got 3\\)" "$K" track --frames "$S/frames" --model body --out "$T/p.jsonl" --subject-height 3
must_fail "--subject-height with --no-calibrate" "--subject-height and --no-calibrate exclude each other" "$K" track --frames "$S/frames" --model body --out "$T/p.jsonl" --subject-height 1.7 --no-calibrate
must_fail "pipeline --subject-height with --init" "--subject-height sizes the body found without --init" "$K" pipeline --cameras "$S/cameras.json" --silhouettes "$S/silhouettes" --init "$S/init.json" --out "$T/pl" --subject-height 1.7 -q
[[ ! -s "$T/p.jsonl" ]] || fail "a refused run left poses behind"
[[ ! -e "$T/pl" ]] || fail "a refused pipeline made its output folder"

# --- poses files are not clobbered; --force; --resume
"$K" "${TRACK[@]}" --out "$T/full.jsonl"
[[ $(wc -l < "$T/full.jsonl") == 6 ]] || fail "expected 6 records"
cp "$T/full.jsonl" "$T/keep.jsonl"
must_fail "track over an existing poses file" "exists: pass --force" "$K" "${TRACK[@]}" --out "$T/full.jsonl"
cmp -s "$T/full.jsonl" "$T/keep.jsonl" || fail "the refused run changed the poses file"
"$K" "${TRACK[@]}" --out "$T/full.jsonl" --force
# An interrupted run: the first 3 records of the uninterrupted one (not `--count 3`,
# whose searches would look ahead at fewer frames), then torn: half of a fourth
# record, no newline (a disk filled up mid-write).
head -n 3 "$T/full.jsonl" > "$T/part.jsonl"
head -c 300 <(sed -n 4p "$T/full.jsonl") >> "$T/part.jsonl"
"$K" eval --truth "$S/truth.jsonl" --poses "$T/part.jsonl" --json > "$T/eval-torn.json" 2> "$T/err.txt" \
  || fail "eval rejected a poses file with a torn last line: $(cat "$T/err.txt")"
grep -q "torn last line" "$T/err.txt" || fail "eval gave no warning about the torn line"
"$K" report --poses "$T/part.jsonl" --out "$T/torn.html" -q 2> "$T/err.txt" || fail "report rejected a torn last line: $(cat "$T/err.txt")"
grep -q "torn last line" "$T/err.txt" || fail "report gave no warning about the torn line"
"$K" export --poses "$T/part.jsonl" --to csv --out "$T/torn.csv" -q 2> "$T/err.txt" || fail "export rejected a torn last line: $(cat "$T/err.txt")"
[[ $(wc -l < "$T/torn.csv") == 4 ]] || fail "export of the torn file: expected a header and 3 rows"
"$K" "${TRACK[@]}" --out "$T/part.jsonl" --resume 2> "$T/err.txt" || fail "resume: $(cat "$T/err.txt")"
py "$T/full.jsonl" "$T/part.jsonl" <<'PY' || fail "the resumed file differs from the uninterrupted run"
import json, sys
a = [json.loads(l) for l in open(sys.argv[1])]
b = [json.loads(l) for l in open(sys.argv[2])]
assert [r["frame"] for r in b] == list(range(6)), [r["frame"] for r in b]
worst = max(abs(x - y) for ra, rb in zip(a, b) for j in ra["joints"] for x, y in zip(ra["joints"][j], rb["joints"][j]))
assert worst < 1e-5, worst  # EM stops at a relative change of 1e-7: a restart from the record is within a few µm
print(f"ok: --resume after a torn line gives the uninterrupted run's poses within 1e-5 m (max joint difference {worst:.2g} m)")
PY
cp "$T/part.jsonl" "$T/part-done.jsonl"
"$K" "${TRACK[@]}" --out "$T/part.jsonl" --resume || fail "resume of a finished file"
cmp -s "$T/part.jsonl" "$T/part-done.jsonl" || fail "resuming a finished file changed it"
head -3 "$T/full.jsonl" > "$T/other.jsonl"
must_fail "--resume with other options" "cannot resume" "$K" "${TRACK[@]}" --out "$T/other.jsonl" --resume --max-points 200
sed 's/^name: hand$/name: hand2/' models/hand.yaml > "$T/hand2.yaml"
must_fail "--resume with another model" "cannot resume.*model 'hand', but this run tracks model 'hand2'" "$K" "${TRACK[@]}" --model "$T/hand2.yaml" --out "$T/other.jsonl" --resume
[[ $(wc -l < "$T/other.jsonl") == 3 ]] || fail "a refused resume changed the file"

# --- --out equal to an input
cp "$S/init.json" "$T/init-copy.json"
must_fail "track --out = --init" "is the input file" "$K" track --model hand --frames "$S/frames" --init "$T/init-copy.json" -q --out "$T/init-copy.json" --force
cmp -s "$S/init.json" "$T/init-copy.json" || fail "the init file was overwritten"
cp "$S/frames/000000.binvox" "$T/frame0.binvox"
must_fail "track --out = a frame" "frame 0 of the input" "$K" "${TRACK[@]}" --out "$S/frames/000000.binvox" --force
cmp -s "$S/frames/000000.binvox" "$T/frame0.binvox" || fail "a frame was overwritten"
must_fail "export --out = --poses" "is the input file" "$K" export --poses "$T/keep.jsonl" --to csv --out "$T/keep.jsonl" --force

# --- special files as --out: written in place, never replaced
"$K" report --poses "$T/full.jsonl" --out /dev/null -q
[[ -c /dev/null ]] || fail "/dev/null is no longer a device"
mkfifo "$T/fifo"
(cat "$T/fifo" > "$T/from-fifo.csv") &
"$K" export --poses "$T/full.jsonl" --to csv --out "$T/fifo" -q
wait
[[ -p "$T/fifo" ]] || fail "the named pipe was replaced"
[[ $(wc -l < "$T/from-fifo.csv") == 7 ]] || fail "the csv did not come through the pipe"
"$K" export --poses "$T/full.jsonl" --to csv --out "$T/target.csv" -q
ln -s "$T/target.csv" "$T/link.csv"
"$K" export --poses "$T/full.jsonl" --to bvh --out "$T/link.csv" --force -q
[[ -L "$T/link.csv" ]] && grep -q HIERARCHY "$T/target.csv" || fail "the symlink was replaced or its target not written"
must_fail "export over an existing file" "exists: pass --force" "$K" export --poses "$T/full.jsonl" --to csv --out "$T/target.csv"
if [[ -c /dev/full ]]; then
  must_fail "report --out /dev/full" "/dev/full.*write failed" "$K" report --poses "$T/full.jsonl" --out /dev/full -q
  must_fail "eval > /dev/full" "stdout.*write failed" sh -c "'$K' eval --truth '$S/truth.jsonl' --poses '$T/full.jsonl' > /dev/full"
  [[ -c /dev/full ]] || fail "/dev/full is no longer a device"
fi

# --- duplicate frames, absurd frame rate
cat "$T/full.jsonl" <(head -1 "$T/full.jsonl") > "$T/dup.jsonl"
must_fail "export of duplicate frames" "frame 0.*more than once" "$K" export --poses "$T/dup.jsonl" --to csv --out "$T/dup.csv"
must_fail "export --fps 1e-300" "frame rate" "$K" export --poses "$T/full.jsonl" --to gltf --out "$T/x.gltf" --fps 1e-300
must_fail "export --bone-names mixamo of a hand" "model 'hand' is not a humanoid body" \
  "$K" export --poses "$T/full.jsonl" --to bvh --bone-names mixamo --out "$T/rig.bvh"
must_fail "export --bone-names unity to trc" "bvh and gltf, not trc" \
  "$K" export --poses "$T/full.jsonl" --to trc --fps 30 --bone-names unity --out "$T/rig.trc"
[[ ! -e "$T/rig.bvh" && ! -e "$T/rig.trc" ]] || fail "a refused --bone-names export left a file"

# --- memory bombs: an 8 MB binvox file declaring a full 1024^3 grid
mkdir -p "$T/bomb"
py "$T/bomb/000000.binvox" <<'PY'
import sys
n = 1024 ** 3
with open(sys.argv[1], "wb") as f:
    f.write(b"#binvox 1\ndim 1024 1024 1024\ntranslate 0 0 0\nscale 1\ndata\n")
    f.write(b"\x01\xff" * (n // 255) + bytes([1, n % 255]))
PY
must_fail "binvox run-length bomb" "000000.binvox.*over the memory budget.*--max-memory" "$K" track --model hand --frames "$T/bomb" --init "$S/init.json" -q --out "$T/bomb.jsonl"
must_fail "binvox bomb in report" "000000.binvox.*over the memory budget" "$K" report --poses "$T/full.jsonl" --frames "$T/bomb" --out "$T/bomb.html" -q
must_fail "binvox bomb in render" "000000.binvox.*over the memory budget" "$K" render --poses "$T/full.jsonl" --frames "$T/bomb" --out "$T/bomb-render"
# A 1.7 MB full 600^3 grid (2.6 GB of points) and a 16 MB empty 1x46340x46340 one (a 2 GB slab).
mkdir -p "$T/bomb600" "$T/bombflat"
py "$T/bomb600/000000.binvox" "$T/bombflat/000000.binvox" <<'PY'
import sys
def write(path, dims, value):
    n = dims[0] * dims[1] * dims[2]
    with open(path, "wb") as f:
        f.write(b"#binvox 1\ndim %d %d %d\ntranslate 0 0 0\nscale 1\ndata\n" % tuple(dims))
        f.write(bytes([value, 255]) * (n // 255) + (bytes([value, n % 255]) if n % 255 else b""))
write(sys.argv[1], (600, 600, 600), 1)
write(sys.argv[2], (1, 46340, 46340), 0)
PY
must_fail "binvox full 600^3" "000000.binvox.*over the memory budget" "$K" track --model hand --frames "$T/bomb600" --init "$S/init.json" -q --out "$T/bomb600.jsonl"
must_fail "binvox empty 1x46340x46340" "000000.binvox.*(over the memory budget|no occupied|empty)" "$K" track --model hand --frames "$T/bombflat" --init "$S/init.json" -q --out "$T/bombflat.jsonl"
[[ ! -s "$T/bombflat.jsonl" ]] || fail "a refused run left poses behind"

# --- insane numbers that feed geometry
must_fail "synth hand --voxel-size 10" "too coarse|voxel" "$K" synth hand --out "$T/coarse" --count 2 --voxel-size 10 -q
C=data/capture-sample
must_fail "carve --voxel-size 1e300" "voxel_size" "$K" carve --cameras $C/cameras.json --silhouettes $C/silhouettes --voxel-size 1e300 --out "$T/carve"
py $C/cameras.json "$T/cams-fx.json" "$T/cams-dist.json" "$T/cams-inf.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["cameras"][0]["K"][0][0] = 1e300; json.dump(c, open(sys.argv[2], "w"))
c = json.load(open(sys.argv[1]))
c["cameras"][1]["dist"][0] = 1e300; json.dump(c, open(sys.argv[3], "w"))
c = json.load(open(sys.argv[1]))
c["cameras"][2]["K"][1][1] = 1e-300; json.dump(c, open(sys.argv[2].replace("fx", "fy-tiny"), "w"))
open(sys.argv[4], "w").write(open(sys.argv[1]).read().replace("489.7596580444023", "1e999", 1))
PY
must_fail "camera fx 1e300" "cams-fx.json.*fx and fy" "$K" carve --cameras "$T/cams-fx.json" --silhouettes $C/silhouettes --voxel-size 0.05 --out "$T/carve"
must_fail "camera fy 1e-300" "cams-fy-tiny.json.*fx and fy" "$K" carve --cameras "$T/cams-fy-tiny.json" --silhouettes $C/silhouettes --voxel-size 0.05 --out "$T/carve"
must_fail "camera distortion 1e300" "cams-dist.json.*dist" "$K" carve --cameras "$T/cams-dist.json" --silhouettes $C/silhouettes --voxel-size 0.05 --out "$T/carve"
must_fail "1e999 in cameras.json" "cams-inf.json" "$K" carve --cameras "$T/cams-inf.json" --silhouettes $C/silhouettes --voxel-size 0.05 --out "$T/carve"
BVH=data/mocap/bandai-namco/dataset-2_run_normal_001.bvh
# A background-subtraction option out of range: refused naming the flag, in both commands.
must_fail "silhouettes --chroma-threshold 3" "^--chroma-threshold: Value 3 not in range" "$K" silhouettes --images "$T/none" --background "$T/none" --out "$T/sil" --chroma-threshold 3
must_fail "pipeline --close-radius 99" "^--close-radius: Value 99 is not .auto. nor a radius from 0 to 50" "$K" pipeline --cameras $C/cameras.json --images "$T/none" --background "$T/none" --out "$T/pipe" --close-radius 99
must_fail "pipeline --open-radius often" "^--open-radius: Value often is not 'auto' nor a radius from 0 to 50" "$K" pipeline --cameras $C/cameras.json --images "$T/none" --background "$T/none" --out "$T/pipe" --open-radius often
must_fail "silhouettes --open-radius -1" "^--open-radius: Value -1 is not 'auto' nor a radius" "$K" silhouettes --images "$T/none" --background "$T/none" --out "$T/sil" --open-radius -1
[[ ! -e "$T/sil" && ! -e "$T/pipe" ]] || fail "a refused option left an output folder"
must_fail "synth body --clip-scale 1e300" "clip_scale must be between.*got 1e\+300$" "$K" synth body --motion $BVH --out "$T/clip" --count 2 --clip-scale 1e300
py $BVH "$T/huge.bvh" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
first = lines.index("MOTION") + 3  # MOTION, Frames:, Frame Time:, then frame 0
values = lines[first].split()
values[1] = "1e300"
lines[first] = " ".join(values)
open(sys.argv[2], "w").write("\n".join(lines))
PY
must_fail "BVH value 1e300" "huge.bvh:[0-9]+: frame 0, value 2: '1e300' is out of range" "$K" synth body --motion "$T/huge.bvh" --out "$T/huge" --count 2
sed 's/radius: 0\.[0-9]*/radius: 1e300/' models/hand.yaml > "$T/huge-radius.yaml"
must_fail "model radius 1e300" "huge-radius.yaml:[0-9]+: .*radius.*out of range" "$K" "${TRACK[@]}" --model "$T/huge-radius.yaml" --out "$T/r.jsonl"
py "$T/deep.yaml" <<'PY'
import sys
open(sys.argv[1], "w").write("name: deep\nsegments: " + "[" * 20000 + "]" * 20000 + "\n")
PY
must_fail "deeply nested YAML" "deep.yaml.*(nest|deep)" "$K" "${TRACK[@]}" --model "$T/deep.yaml" --out "$T/d.jsonl"

echo "hardening CLI: all checks passed"
