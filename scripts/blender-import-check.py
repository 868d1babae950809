"""Run by scripts/blender-import-check.sh inside Blender (blender -b --python):
imports kcgmm's body BVH (--bone-names mixamo) and glTF (--bone-names unity) as
a user would, and checks that Blender builds armatures with the rig's bone
names, that their rest pose is a T-pose (arm bones horizontal along ±X, leg
bones vertical), and that the animated bones' heads are the poses file's joints.

    blender -b --factory-startup --python scripts/blender-import-check.py -- WORK_DIR
"""
import json
import math
import sys

import builtins

import bpy

# Debian 12's Blender 3.4 runs on Python 3.11, whose open() no longer accepts
# the mode 'rU' that Blender 3.4's BVH importer (import_bvh.py) passes: map it
# to 'r' (the same meaning since Python 3).
# Its glTF importer uses numpy's alias np.bool, removed in the numpy (1.24) Debian
# 12 ships: restore the alias.
import numpy
numpy.bool = bool
_open = builtins.open
builtins.open = lambda file, mode="r", *a, **k: _open(file, mode.replace("U", ""), *a, **k)

work = sys.argv[sys.argv.index("--") + 1]
records = [json.loads(l) for l in open(f"{work}/truth.jsonl") if l.strip()]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


RIG = [  # (Mixamo, Unity, the model's point)
    ("Hips", "Hips", "pelvis"), ("Neck", "Neck", "neck"),
    ("LeftArm", "LeftUpperArm", "left_shoulder"), ("LeftForeArm", "LeftLowerArm", "left_elbow"),
    ("LeftHand", "LeftHand", "left_wrist"), ("RightArm", "RightUpperArm", "right_shoulder"),
    ("RightForeArm", "RightLowerArm", "right_elbow"), ("RightHand", "RightHand", "right_wrist"),
    ("LeftUpLeg", "LeftUpperLeg", "left_hip"), ("LeftLeg", "LeftLowerLeg", "left_knee"),
    ("LeftFoot", "LeftFoot", "left_ankle"), ("RightUpLeg", "RightUpperLeg", "right_hip"),
    ("RightLeg", "RightLowerLeg", "right_knee"), ("RightFoot", "RightFoot", "right_ankle"),
]


def armature():
    arms = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    return arms[0] if len(arms) == 1 else None


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def verify(label, column, prefix, frame_of):
    ob = armature()
    check(ob is not None, f"{label}: one armature imported")
    if ob is None:
        return
    names = {b.name for b in ob.data.bones}
    want = {prefix + r[column] for r in RIG} | {prefix + "Spine", prefix + "Head"}
    check(want <= names, f"{label}: bones {sorted(want - names)} missing" if not want <= names
          else f"{label}: every rig bone present ({len(names)} bones)")
    # Rest pose (armature space = world here): upper arm to forearm along ±X, thigh to shin along -Z.
    rest = {b.name: ob.matrix_world @ b.head_local for b in ob.data.bones}
    worst = 0.0
    for side, sign in (("Left", 1), ("Right", -1)):
        r = {x[2]: prefix + x[column] for x in RIG}
        s = side.lower() + "_"
        for a, b, axis in ((s + "shoulder", s + "elbow", (sign, 0, 0)), (s + "elbow", s + "wrist", (sign, 0, 0)),
                           (s + "hip", s + "knee", (0, 0, -1)), (s + "knee", s + "ankle", (0, 0, -1))):
            d = unit(rest[r[b]] - rest[r[a]])
            worst = max(worst, max(abs(d[i] - axis[i]) for i in range(3)))
    check(worst < 1e-4, f"{label}: rest pose is a T-pose (arm bones along ±X, leg bones along -Z; worst {worst:.1e})")
    worst = 0.0
    for f, rec in enumerate(records):
        bpy.context.scene.frame_set(frame_of(f))
        for x in RIG:
            pb = ob.pose.bones[prefix + x[column]]
            p = ob.matrix_world @ pb.head
            worst = max(worst, math.dist(p, rec["joints"][x[2]]))
    check(worst < 1e-3, f"{label}: animated bone heads on the poses file's joints, {len(records)} frames "
          f"(largest distance {worst:.2e} m)")


bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=f"{work}/mixamo.bvh", axis_forward="-Z", axis_up="Y", global_scale=1.0,
                        frame_start=1, use_fps_scale=False)
verify("BVH --bone-names mixamo", 0, "mixamorig:", lambda f: f + 1)

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.context.scene.render.fps = 30
bpy.ops.import_scene.gltf(filepath=f"{work}/unity.glb")
verify("glTF --bone-names unity", 1, "", lambda f: f)  # the glTF importer puts key k at frame k

print(f"blender {bpy.app.version_string}: {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
