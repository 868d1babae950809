#!/usr/bin/env bash
# `kcgmm pipeline` end to end on the shared capture sample (ready silhouettes):
# carve → track from frame 0's joints → eval; checks the files it writes, the
# accuracy (mean joint error < 8 cm, no lost frame), and that bad input fails
# with the file named and no output folder left behind.
# Usage: pipeline_cli_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$1
S=data/capture-sample
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$K" pipeline --cameras $S/cameras.json --silhouettes $S/silhouettes --init $S/init_joints.json \
  --out "$T/run" --truth $S/truth.jsonl --keep-frames -q > "$T/table.txt"
[[ $(ls "$T/run/frames" | wc -l) == 40 ]] || fail "expected 40 binvox frames (--keep-frames)"
[[ $(wc -l < "$T/run/poses.jsonl") == 40 ]] || fail "expected 40 pose lines"
grep -q "HumanEva-style" "$T/table.txt" || fail "no HumanEva table printed"
/usr/bin/python3 - "$T/run/eval.json" <<'PY' || fail "accuracy"
import json, sys
r = json.load(open(sys.argv[1]))
mean, lost = r["joint_error"]["mean"], r["lost_frames"]
print(f"capture sample through kcgmm pipeline: mean joint error {100*mean:.2f} cm, relative {100*r['relative_joint_error']['mean']:.2f} cm, lost {lost}")
assert r["frames"]["evaluated"] == 40, r["frames"]["evaluated"]
assert mean < 0.08 and lost == 0, (mean, lost)
PY

# Bad input: a silhouette folder without the cameras' subfolders.
mkdir -p "$T/empty"
if "$K" pipeline --cameras $S/cameras.json --silhouettes "$T/empty" --init $S/init_joints.json --out "$T/bad" -q 2> "$T/err.txt"; then
  fail "accepted a silhouette folder without camera folders"
fi
grep -q "$T/empty/C1" "$T/err.txt" || fail "error does not name the missing folder: $(cat "$T/err.txt")"
[[ ! -e "$T/bad" ]] || fail "left an output folder behind after bad input"
# Neither --images nor --silhouettes.
if "$K" pipeline --cameras $S/cameras.json --init $S/init_joints.json --out "$T/bad2" -q 2> /dev/null; then
  fail "ran without images or silhouettes"
fi
echo "pipeline CLI: all checks passed"
