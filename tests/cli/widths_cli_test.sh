#!/usr/bin/env bash
# Segment widths from the hull through the command line (calibrate_widths.hpp),
# on the capture sample (another tool's capsule body, 40 frames, carved here):
#   - `kcgmm track --model body` widens the torso and legs by default and says
#     so; without --init it is more accurate than with the model's widths
#     (measured 8.55 cm against 9.09), from the joint init as accurate (3.02
#     against 3.01; docs/measurements.md "The outlier component and the parameter test");
#   - the calibration is deterministic: a run cut after 20 frames and resumed
#     (--resume measures the widths again from the same start) gives the records
#     of the whole run, apart from "seconds";
#   - --calibrate-widths none and --no-calibrate keep the model's widths, and a
#     list of names widens only those;
#   - calibrated widths bring the outlier component (weight 0.02) and the
#     parameter test (0.05 voxel, fewer EM iterations) unless given, 0 included;
#   - an init with its arms labelled the other way round gives the right init's
#     records, and says so; --init-as-given keeps the labels;
#   - --convention-frames 10 with an init of 10 frames' joints (the sample's own
#     joints, another tool's convention) measures the convention on all 10: the
#     same segments, joints nearer the sample's (measured 2.88 cm against 3.02);
#     without --init, with --joint-convention model, or with an init that is not
#     JSON lines, it is refused;
#   - the convention's left and right are pooled by default and say so;
#     --convention-sides own keeps each side's: the same segments, other joints.
# Usage: widths_cli_test.sh KCGMM_BINARY   (run from the source root)
set -euo pipefail
K=$1
S=data/capture-sample
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
without_seconds() { sed -E -e 's/"seconds": ?[^,]*,//' "$1"; }
mean_cm() {
  "$K" eval --truth $S/truth.jsonl --poses "$1" --relative-to pelvis --json --out "$T/eval.json"
  /usr/bin/python3 -c 'import json,sys; print("%.3f" % (100 * json.load(open(sys.argv[1]))["joint_error"]["mean"]))' "$T/eval.json"
}

"$K" carve --cameras $S/cameras.json --silhouettes $S/silhouettes --out "$T/frames" --threads 2 -q > /dev/null
TRACK=(track --model body --frames "$T/frames" --init $S/init_joints.json --threads 2)

"$K" "${TRACK[@]}" --out "$T/wide.jsonl" 2> "$T/wide.log"
grep -qE "segment widths calibrated to the hull over 5 fitted frames in [0-9.]+ s \(factor across the axis\): torso [0-9.]+ x [0-9.]+ left_thigh" "$T/wide.log" ||
  fail "no widths line: $(grep -i width "$T/wide.log")"
grep -q "left_upper_arm" <(grep "widths calibrated" "$T/wide.log") && fail "an arm was widened by default"
# A warning that comes back frame after frame (a segment with almost no points)
# is printed once, then counted: "warning: repeated N times: ...", N the records' count - 1.
/usr/bin/python3 - "$T/wide.jsonl" "$T/wide.log" <<'PY' || fail "the repeated warnings on stderr do not match the records"
import collections, json, re, sys
records = collections.Counter()
for line in open(sys.argv[1]):
    for w in json.loads(line).get("warnings", []):
        m = re.match(r"segment '([^']+)' explains almost no points", w)
        if m:
            records[m.group(1)] += 1
log = open(sys.argv[2]).read()
printed = collections.Counter(re.findall(r"warning: \S+: segment '([^']+)' explains almost no points", log))
repeated = {s: int(n) for n, s in re.findall(r"warning: repeated (\d+) times: segment '([^']+)' explains", log)}
print(f"segment warnings in the records {dict(records)}, printed {dict(printed)}, repeated {repeated}")
assert records, "the capture sample has no segment warning to test with"
for s, n in records.items():
    assert printed[s] == 1, (s, printed[s])
    assert repeated.get(s, 0) == n - 1, (s, n, repeated.get(s))
assert set(printed) == set(records) and set(repeated) <= set(records)
PY
"$K" "${TRACK[@]}" --out "$T/model.jsonl" --calibrate-widths none 2> "$T/model.log"
grep -q "widths calibrated" "$T/model.log" && fail "--calibrate-widths none still calibrated"
"$K" "${TRACK[@]}" --out "$T/fixed.jsonl" --no-calibrate 2> "$T/fixed.log"
grep -q "widths calibrated" "$T/fixed.log" && fail "--no-calibrate still calibrated the widths"
# The options that go with the widths: on by default, off without the widths or when given.
grep -q "outlier component on, weight 0.02$" "$T/wide.log" || fail "no outlier line: $(grep -i outlier "$T/wide.log")"
grep -q '"outlier_weight": *0.02' "$T/wide.jsonl" || fail "the records do not have the outlier component on"
grep -q "outlier component" "$T/model.log" && fail "--calibrate-widths none turned the outlier component on"
grep -q '"outlier_weight"' "$T/model.jsonl" && fail "--calibrate-widths none: the records have an outlier weight"
"$K" "${TRACK[@]}" --out "$T/off.jsonl" --outlier-weight 0 --parameter-tolerance 0 2> "$T/off.log"
grep -q "outlier component" "$T/off.log" && fail "--outlier-weight 0 left the outlier component on"
iterations() { sed -nE 's/.*mean ([0-9.]+) iterations.*/\1/p' "$1"; }
/usr/bin/python3 -c "import sys; sys.exit(not ($(iterations "$T/wide.log") < 0.7 * $(iterations "$T/off.log")))" ||
  fail "the parameter test did not cut the EM iterations: $(iterations "$T/wide.log") against $(iterations "$T/off.log")"
echo "ok: outlier and parameter test with the widths ($(iterations "$T/wide.log") EM iterations a frame, $(iterations "$T/off.log") without)"
wide=$(mean_cm "$T/wide.jsonl")
model=$(mean_cm "$T/model.jsonl")
echo "capture sample from its joints: widths from the hull $wide cm, the model's $model cm"
/usr/bin/python3 -c "import sys; sys.exit(not ($wide < 3.2 and $model < 3.2))" ||
  fail "from the joints: widths from the hull $wide cm, the model's $model, not both below 3.2"
"$K" track --model body --frames "$T/frames" --threads 2 --out "$T/wide-auto.jsonl" -q
"$K" track --model body --frames "$T/frames" --threads 2 --out "$T/model-auto.jsonl" -q --calibrate-widths none
wide=$(mean_cm "$T/wide-auto.jsonl")
model=$(mean_cm "$T/model-auto.jsonl")
echo "capture sample without --init: widths from the hull $wide cm, the model's $model cm"
/usr/bin/python3 -c "import sys; sys.exit(not ($wide < 9.0 and $wide < $model - 0.1))" ||
  fail "without --init: widths from the hull $wide cm, not below 9.0 and 0.1 under the model's $model"

# Only the named segments.
"$K" "${TRACK[@]}" --out "$T/torso.jsonl" --calibrate-widths torso 2> "$T/torso.log"
grep -qE "\(factor across the axis\): torso [0-9.]+ x [0-9.]+$" "$T/torso.log" ||
  fail "--calibrate-widths torso: $(grep widths "$T/torso.log")"

# Cut after 20 frames, resumed: the whole run's records.
"$K" "${TRACK[@]}" --out "$T/part.jsonl" --count 20 -q
"$K" "${TRACK[@]}" --out "$T/part.jsonl" --resume -q
diff <(without_seconds "$T/part.jsonl") <(without_seconds "$T/wide.jsonl") > /dev/null ||
  fail "a resumed run differs from the whole run"
echo "ok: resumed run = whole run (40 records)"

# An init whose arms are labelled the other way round is renamed back (initialize.hpp): the
# records are the right init's, and stderr says so; --init-as-given keeps the labels.
/usr/bin/python3 - $S/init_joints.json "$T/swapped.json" <<'PY'
import json, sys
record = json.load(open(sys.argv[1]))
arm = ("shoulder", "elbow", "wrist")
flip = lambda n: n.replace("left_", "right_") if n.startswith("left_") else n.replace("right_", "left_")
record["joints"] = {(flip(n) if any(a in n for a in arm) else n): p for n, p in record["joints"].items()}
json.dump(record, open(sys.argv[2], "w"))
PY
"$K" track --model body --frames "$T/frames" --init "$T/swapped.json" --threads 2 --out "$T/swapped.jsonl" 2> "$T/swapped.log"
grep -q "swapped.json: the init's limbs below left_shoulder and right_shoulder are exchanged" "$T/swapped.log" ||
  fail "no line for the exchanged arms: $(grep -i exchang "$T/swapped.log")"
diff <(without_seconds "$T/swapped.jsonl") <(without_seconds "$T/wide.jsonl") > /dev/null ||
  fail "the swapped init, renamed back, does not give the right init's records"
"$K" track --model body --frames "$T/frames" --init "$T/swapped.json" --threads 2 --count 2 --init-as-given \
  --out "$T/as-given.jsonl" 2> "$T/as-given.log"
grep -q "exchanged" "$T/as-given.log" && fail "--init-as-given still renamed the init"
echo "ok: an init with its arms exchanged tracks as the right one; --init-as-given keeps it"

# The joint convention measured on several frames of the init (track.hpp, joint_convention_from_init).
head -10 $S/truth.jsonl > "$T/init10.jsonl"
"$K" track --model body --frames "$T/frames" --init "$T/init10.jsonl" --threads 2 --out "$T/conv1.jsonl" -q
"$K" track --model body --frames "$T/frames" --init "$T/init10.jsonl" --threads 2 --convention-frames 10 \
  --out "$T/conv10.jsonl" 2> "$T/conv10.log"
grep -q "init10.jsonl: 9 later records within 10 frames of the first for the joint convention" "$T/conv10.log" ||
  fail "no line for the init's later records: $(grep -i convention "$T/conv10.log")"
grep -q "joint convention from the init measured on 10 frames (each component the median)" "$T/conv10.log" ||
  fail "the convention does not say it was measured on 10 frames: $(grep -i convention "$T/conv10.log")"
segments() { /usr/bin/python3 -c 'import json,sys; [print(json.dumps(json.loads(l)["segments"], sort_keys=True)) for l in open(sys.argv[1])]' "$1"; }
diff <(segments "$T/conv1.jsonl") <(segments "$T/conv10.jsonl") > /dev/null ||
  fail "--convention-frames moved the segments, not only the reported joints"
one=$(mean_cm "$T/conv1.jsonl")
ten=$(mean_cm "$T/conv10.jsonl")
echo "capture sample from its joints: convention from 1 frame $one cm, from 10 frames $ten cm"
/usr/bin/python3 -c "import sys; sys.exit(not ($ten < $one))" || fail "10 frames' convention $ten cm, not below 1 frame's $one"
# Left and right pooled (joint_convention.hpp, JointConventionOptions::pool_sides): the default says
# so; --convention-sides own measures each side on its own; the track is the same, only the joints move.
"$K" track --model body --frames "$T/frames" --init $S/init_joints.json --threads 2 --out "$T/pooled.jsonl" \
  2> "$T/pooled.log"
"$K" track --model body --frames "$T/frames" --init $S/init_joints.json --threads 2 --convention-sides own \
  --out "$T/own.jsonl" 2> "$T/own.log"
grep -q "joint convention from the init, left and right pooled as mirror images (6 pairs)" "$T/pooled.log" ||
  fail "the default convention does not say its sides were pooled: $(grep -i convention "$T/pooled.log")"
grep "joint convention" "$T/own.log" | grep -q pooled && fail "--convention-sides own still pooled the sides"
diff <(segments "$T/pooled.jsonl") <(segments "$T/own.jsonl") > /dev/null ||
  fail "--convention-sides moved the segments, not only the reported joints"
joints() { /usr/bin/python3 -c 'import json,sys; [print(json.dumps(json.loads(l)["joints"], sort_keys=True)) for l in open(sys.argv[1])]' "$1"; }
diff <(joints "$T/pooled.jsonl") <(joints "$T/own.jsonl") > /dev/null && fail "--convention-sides own gave the pooled joints"
echo "capture sample from its joints: sides pooled $(mean_cm "$T/pooled.jsonl") cm, each its own $(mean_cm "$T/own.jsonl") cm"
refused() {  # refused NAME PATTERN ARGS...: kcgmm track ARGS exits non-zero, stderr matching PATTERN
  local name=$1 pattern=$2; shift 2
  if "$K" track --model body --frames "$T/frames" --threads 2 --out "$T/refused.jsonl" "$@" 2> "$T/err.txt"; then
    fail "$name: exit 0"
  fi
  grep -qE -- "$pattern" "$T/err.txt" || fail "$name: stderr lacks /$pattern/: $(head -c 400 "$T/err.txt")"
  echo "ok: $name -> $(head -1 "$T/err.txt")"
}
refused "--convention-frames without --init" "--convention-frames: needs --init FILE with joints" --convention-frames 5
refused "--convention-frames with --joint-convention model" "not with --joint-convention model" \
  --init "$T/init10.jsonl" --convention-frames 5 --joint-convention model
/usr/bin/python3 -c 'import json,sys; json.dump(json.load(open(sys.argv[1])), open(sys.argv[2], "w"), indent=1)' \
  $S/init_joints.json "$T/pretty.json"
refused "--convention-frames with a pretty-printed init" "pretty.json: an init of several frames needs JSON lines" \
  --init "$T/pretty.json" --convention-frames 5
refused "--convention-sides mirrored" "convention-sides" --init $S/init_joints.json --convention-sides mirrored
[[ ! -e "$T/refused.jsonl" ]] || fail "a refused run left poses behind"
