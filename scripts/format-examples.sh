#!/usr/bin/env bash
# Runs every copy-paste example of docs/input-formats.md and docs/export.md
# (the fenced ```sh and ```python blocks between "<!-- examples:begin -->" and
# "<!-- examples:end -->"), in order, each file's in a fresh directory, with
# BUILD/bin on PATH and BUILD/python on PYTHONPATH; then checks their results:
# every input format tracks to the same poses as the binvox frames it was
# converted from, and the exports hold what the poses file holds.
# Usage: scripts/format-examples.sh [BUILD_DIR] [WORK_DIR]   (defaults: build, a new /tmp dir)
# Needs: kcgmm-cli and kcgmm_python built; /usr/bin/python3 with numpy and
# Debian's python3-openvdb (scripts/install-deps.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
work=${2:-$(mktemp -d /tmp/kcgmm-format-examples.XXXXXX)}
mkdir -p "$work"
export PATH="$build/bin:$PATH" PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}"
# The examples that read the repository's data/ find it here (from the
# repository root, copy-pasted, they default to ".").
export KCGMM_ROOT="$root"
[ -x "$build/bin/kcgmm" ] || { echo "format-examples: no $build/bin/kcgmm (build kcgmm-cli)"; exit 1; }

# Splits a document's example section into numbered block files: NN.sh / NN.py.
extract() {  # doc, out_dir
  /usr/bin/python3 - "$1" "$2" <<'PY'
import pathlib, re, sys
text = pathlib.Path(sys.argv[1]).read_text()
m = re.search(r"<!-- examples:begin -->(.*?)<!-- examples:end -->", text, re.S)
if not m:
    sys.exit(f"{sys.argv[1]}: no <!-- examples:begin --> ... <!-- examples:end --> section")
blocks = re.findall(r"^```(sh|python)\n(.*?)^```$", m.group(1), re.S | re.M)
if not blocks:
    sys.exit(f"{sys.argv[1]}: no ```sh or ```python block in the examples section")
out = pathlib.Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
for i, (lang, body) in enumerate(blocks):
    (out / f"{i:02d}.{'sh' if lang == 'sh' else 'py'}").write_text(body)
print(f"{sys.argv[1]}: {len(blocks)} blocks")
PY
}

run_doc() {  # doc, dir
  local doc=$1 dir=$2
  rm -rf "$dir" && mkdir -p "$dir"
  extract "$root/$doc" "$dir.blocks"
  for block in "$dir.blocks"/*; do
    echo "---- $doc, block $(basename "$block")"
    sed 's/^/    /' "$block"
    case $block in
      *.sh) (cd "$dir" && bash -euo pipefail "$block") ;;
      *.py) (cd "$dir" && /usr/bin/python3 "$block") ;;
    esac || { echo "format-examples: FAILED: $doc, block $(basename "$block") (in $dir)"; exit 1; }
  done
}

run_doc docs/input-formats.md "$work/input"
run_doc docs/export.md "$work/export"

echo "---- checks"
/usr/bin/python3 - "$work" <<'PY'
import csv, json, pathlib, sys
import numpy as np

work = pathlib.Path(sys.argv[1])
failures = []

def check(name, ok, detail=""):
    print(f"{'ok  ' if ok else 'FAIL'} {name}{f' ({detail})' if detail else ''}")
    if not ok:
        failures.append(name)

def records(path):
    return [json.loads(line) for line in open(path) if line.strip()]

def max_joint_distance(a, b):
    worst = 0.0
    for ra, rb in zip(a, b):
        for name, p in ra["joints"].items():
            worst = max(worst, float(np.linalg.norm(np.subtract(p, rb["joints"][name]))))
    return worst

inp = work / "input"
reference = records(inp / "binvox.jsonl")
check("binvox: one pose per frame", len(reference) == 60, f"{len(reference)} records")
truth = records(inp / "seq/truth.jsonl")
distances = [float(np.linalg.norm(np.subtract(p, t["joints"][name])))
             for r, t in zip(reference, truth) for name, p in r["joints"].items()]
check("binvox: tracked, mean joint error under half a voxel (2.5 mm)", np.mean(distances) < 0.0025,
      f"mean {np.mean(distances) * 1000:.2f} mm, max {np.max(distances) * 1000:.2f} mm")
# Every format holds the same points as the binvox frame it came from (the
# grids recompute the centres, so equal to float32 rounding), read back by the
# library here; tracked, they give the same poses: exactly where the points
# are bit-identical, else within a tenth of a voxel (the rounding differences
# of 1e-8 m grow a little over 60 warm-started frames).
import kcgmm
def sorted_points(path):
    p = kcgmm.read_frame(str(path)).to_numpy().astype(np.float64)
    return p[np.lexsort(p.T[::-1])]
binvox_points = [sorted_points(f) for f in sorted((inp / "seq/frames").glob("*.binvox"))]
for name, ext in [("npy-points", "npy"), ("npy-grid", "npy"), ("ply-ascii", "ply"), ("ply-binary", "ply"),
                  ("xyz", "xyz"), ("csv", "csv"), ("vdb", "vdb")]:
    files = sorted((inp / name).glob(f"*.{ext}"))
    worst = 0.0
    same_count = len(files) == len(binvox_points)
    for f, ref in zip(files, binvox_points):
        got = sorted_points(f)
        if got.shape != ref.shape:
            same_count = False
            break
        worst = max(worst, float(np.abs(got - ref).max()))
    check(f"{name}: {len(files)} frames, each the binvox frame's points", same_count and worst < 1e-6,
          f"largest coordinate difference {worst:.1e} m")
    got = records(inp / f"{name}.jsonl")
    d = max_joint_distance(got, reference)
    check(f"{name}: tracked to the binvox poses", len(got) == len(reference) and d < 5e-4,
          f"max joint distance {d * 1000:.4f} mm")
bare = records(inp / "npy-grid-bare.jsonl")
d = max_joint_distance(bare, reference[:1])
check("npy grid with --voxel-size/--origin: frame 0 as binvox", len(bare) == 1 and d < 5e-5, f"{d * 1000:.4f} mm")
glob = records(inp / "glob.jsonl")
check("glob 00000[0-2]: 3 frames, as binvox", len(glob) == 3 and max_joint_distance(glob, reference) < 1e-9)
one = records(inp / "one.jsonl")
check("one frame file: 1 frame", len(one) == 1 and max_joint_distance(one, reference) < 1e-9)
sub = records(inp / "subsampled.jsonl")
check("--max-points 1000: every frame at most 1000 points",
      len(sub) == 60 and all(r["points"] <= 1000 for r in sub), f"{min(r['points'] for r in sub)}..{max(r['points'] for r in sub)}")

def cameras(path):
    return json.load(open(path))["cameras"]
def centre(c):
    R, t = np.array(c["R"]), np.array(c["t"])
    return -R.T @ t
real = cameras(inp / "real-cameras.json")
check("Pose2Sim TOML: 4 cameras renamed cam01..cam04, 1088x1920, distorted",
      [c["name"] for c in real] == ["cam01", "cam02", "cam03", "cam04"]
      and all(c["width"] == 1088 and c["height"] == 1920 and c["dist"][0] != 0 for c in real))
anipose, easymocap = cameras(inp / "anipose-cameras.json"), cameras(inp / "easymocap-cameras.json")
check("anipose TOML in mm, Y-up: the camera 1.2 m above the floor, looking horizontally",
      np.allclose(centre(anipose[0]), [0, 3.0, 1.2]) and abs(np.array(anipose[0]["R"])[2] @ [0, 0, 1]) < 1e-12,
      f"centre {centre(anipose[0]).round(4)}")
check("EasyMocap intri/extri.yml: the same camera as the TOML",
      np.allclose(anipose[0]["R"], easymocap[0]["R"]) and np.allclose(anipose[0]["t"], easymocap[0]["t"])
      and np.allclose(anipose[0]["K"], easymocap[0]["K"]) and np.allclose(anipose[0]["dist"], easymocap[0]["dist"]))

exp = work / "export"
poses = records(exp / "arm/poses.jsonl")
bvh = (exp / "arm/arm.bvh").read_text()
frames_line = [l for l in bvh.splitlines() if l.startswith("Frames:")]
check("BVH: HIERARCHY and one motion line per pose", bvh.startswith("HIERARCHY") and frames_line
      and int(frames_line[0].split()[1]) == len(poses), frames_line[0] if frames_line else "no Frames: line")
rows = list(csv.DictReader(open(exp / "arm/arm.csv")))
d = max(abs(float(row[f"tool_center_{a}"]) - r["joints"]["tool_center"][i])
        for row, r in zip(rows, poses) for i, a in enumerate("xyz"))
check("CSV: one row per pose, tool_center columns equal the poses file", len(rows) == len(poses) and d < 1e-9,
      f"{len(rows)} rows, max difference {d:g} m")
glb = (exp / "arm/arm.glb").read_bytes()
check("glTF binary: glTF magic, version 2", glb[:4] == b"glTF" and int.from_bytes(glb[4:8], "little") == 2)
gltf = json.load(open(exp / "arm/truth.gltf"))
check("glTF JSON: one animation, buffer embedded", len(gltf["animations"]) == 1
      and gltf["buffers"][0]["uri"].startswith("data:"))

trc = (exp / "body/body.trc").read_text().split("\n")
markers = int(trc[2].split("\t")[3])
rows = [l.split("\t") for l in trc[6:] if l]
check("TRC: header, 30 rows of 2 + 3 x markers fields, 30 Hz from \"time\"",
      trc[0].startswith("PathFileType\t4\t(X/Y/Z)\t") and trc[2].split("\t")[:3] == ["30", "30", "30"]
      and len(rows) == 30 and all(len(r) == 2 + 3 * markers for r in rows), f"{len(rows)} rows, {markers} markers")
low = [l.split("\t") for l in (exp / "body/body-6hz.trc").read_text().split("\n")[6:] if l]
raw = np.array([[float(c) for c in r[2:]] for r in rows]) * 1000
smooth = np.array([[float(c) for c in r[2:]] for r in low])
check("TRC --units mm --lowpass 6: millimetres, smoother (smaller frame-to-frame acceleration)",
      np.abs(np.diff(smooth, 2, axis=0)).mean() < np.abs(np.diff(raw, 2, axis=0)).mean()
      and np.abs(smooth - raw).mean() < 20, f"mean |filtered - raw| {np.abs(smooth - raw).mean():.2f} mm")
for name in ("body.mot", "truth.mot"):
    mot = (exp / "body" / name).read_text().split("\n")
    check(f"MOT {name}: OpenSim header, degrees, hip/knee/ankle/arm coordinates",
          mot[1:6] == ["version=1", "nRows=30", mot[3], "inDegrees=yes", "endheader"]
          and {"time", "hip_flexion_r", "knee_angle_l", "ankle_angle_r", "arm_flex_r", "elbow_flex_l"} <= set(mot[6].split("\t")))
c3d = (exp / "body/body.c3d").read_bytes()
check("C3D: key 0x50, Intel parameters, one point per TRC marker, 30 frames",
      c3d[1] == 0x50 and c3d[512 * (c3d[0] - 1) + 3] == 84 and int.from_bytes(c3d[2:4], "little") == markers
      and int.from_bytes(c3d[8:10], "little") == 30)

import re
def bvh_offsets(path):
    text = (exp / "body" / path).read_text()
    return text, {n: np.array([float(v) for v in o.split()])
                  for n, o in re.findall(r"(?:ROOT|JOINT) (\S+)\s*\{\s*OFFSET ([^\n]+)", text)}
mixamo_text, mixamo = bvh_offsets("mixamo.bvh")
unity_text, unity = bvh_offsets("unity.bvh")
mixamo_bones = {"mixamorig:" + b for b in ("Hips", "Spine", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand",
                "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot")}
unity_bones = {"Hips", "Spine", "Neck", "Head", "LeftUpperArm", "LeftLowerArm", "LeftHand", "RightUpperArm", "RightLowerArm",
               "RightHand", "LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "RightUpperLeg", "RightLowerLeg", "RightFoot"}
check("BVH --bone-names mixamo / unity: exactly the rig's bones, Hips the ROOT",
      set(mixamo) == mixamo_bones and set(unity) == unity_bones
      and "ROOT mixamorig:Hips" in mixamo_text and "ROOT Hips" in unity_text)
def along(v, axis):
    return np.linalg.norm(v / np.linalg.norm(v) - np.array(axis)) < 1e-9
check("BVH T-pose rest: forearm and hand OFFSETs along +X (left) / -X (right), shin and foot OFFSETs along -Y",
      all(along(unity[f"Left{b}"], (1, 0, 0)) and along(unity[f"Right{b}"], (-1, 0, 0)) for b in ("LowerArm", "Hand"))
      and all(along(unity[f"{s}{b}"], (0, -1, 0)) for s in ("Left", "Right") for b in ("LowerLeg", "Foot")))
hanging = bvh_offsets("hanging.bvh")[1]
check("BVH --rest model: the arms hang (left_elbow OFFSET along -Y)", along(hanging["left_elbow"], (0, -1, 0)))
glb = (exp / "body/unity.glb").read_bytes()
length = int.from_bytes(glb[12:16], "little")
doc = json.loads(glb[20:20 + length])
names = {n.get("name") for n in doc["nodes"]}
check("glTF --bone-names unity: nodes named as the rig's bones, one skin over them",
      unity_bones <= names and len(doc["skins"]) == 1 and len(doc["skins"][0]["joints"]) == len(unity_bones))

if failures:
    sys.exit(f"format-examples: {len(failures)} check(s) failed: {failures}")
print("format-examples: every example ran and every check passed")
PY
echo "work directory: $work"
