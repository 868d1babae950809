#!/usr/bin/python3
"""A coarse first-frame seed from a visual hull, for footage without an init of joints.

Until automatic initialisation lands (issue 11 item 1), this places an upright
standing template (the 15 HumanEva joints of data/capture-sample/init_joints.json,
a person of known height) on the hull of one frame: the largest 26-connected
blob of voxels gives the height (its vertical extent) and the position (its
horizontal centroid); the template is scaled to that height and turned about the
vertical by YAW degrees (0: facing -y, the body model's front). The yaw is the
one manual input, chosen by looking at a camera image (scripts/real-footage.sh
says which).

Usage: hull-seed.py FRAME.binvox YAW_DEGREES OUT.json [HEIGHT_M]
(HEIGHT_M: the subject's height, when the hull's is wrong: a median-background
hull misses what the subject never uncovered.)
"""
import json
import math
import sys

import numpy as np
from scipy import ndimage

TEMPLATE = "data/capture-sample/init_joints.json"
# The template's top of the head above its ankles' floor: its "head" joint is the
# base of the skull (docs/measurements.md), so add a head's height above it.
HEAD_ABOVE_HEAD_JOINT = 0.20


def read_binvox(path):
    with open(path, "rb") as f:
        if not f.readline().startswith(b"#binvox"):
            sys.exit(f"{path}: not a binvox file")
        dims = translate = None
        scale = 1.0
        while True:
            line = f.readline().strip()
            if line.startswith(b"dim"):
                dims = [int(v) for v in line.split()[1:4]]
            elif line.startswith(b"translate"):
                translate = np.array([float(v) for v in line.split()[1:4]])
            elif line.startswith(b"scale"):
                scale = float(line.split()[1])
            elif line == b"data":
                break
        raw = np.frombuffer(f.read(), dtype=np.uint8)
    values, counts = raw[0::2], raw[1::2]
    occupancy = np.repeat(values, counts).astype(bool)
    # "dim" lists the run order's sizes, slowest first: x, z, y (y fastest).
    grid = occupancy.reshape(dims[0], dims[1], dims[2]).transpose(0, 2, 1)
    voxel = scale / max(dims)
    return grid, translate, voxel


def main(argv):
    if len(argv) not in (4, 5):
        sys.exit(__doc__)
    grid, translate, voxel = read_binvox(argv[1])
    labels, count = ndimage.label(grid, structure=np.ones((3, 3, 3)))
    if count == 0:
        sys.exit(f"{argv[1]}: the hull is empty")
    sizes = ndimage.sum(grid, labels, range(1, count + 1))
    blob = np.argwhere(labels == 1 + int(np.argmax(sizes)))
    points = translate + (blob + 0.5) * voxel
    floor, top = points[:, 2].min(), points[:, 2].max()
    centre = points[:, :2].mean(axis=0)
    template = json.load(open(TEMPLATE))["joints"]
    t = {k: np.array(v) for k, v in template.items()}
    t_floor = min(t["left_ankle"][2], t["right_ankle"][2]) - 0.08
    t_height = t["head"][2] + HEAD_ABOVE_HEAD_JOINT - t_floor
    height = float(argv[4]) if len(argv) == 5 else top - floor
    s = height / t_height
    yaw = math.radians(float(argv[2]))
    rot = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    pelvis = t["pelvis"]
    joints = {}
    for name, p in t.items():
        local = np.array([p[0] - pelvis[0], p[1] - pelvis[1], p[2] - t_floor]) * s
        world = rot @ local + np.array([centre[0], centre[1], floor])
        joints[name] = [round(float(v), 5) for v in world]
    json.dump({"frame": 0, "joints": joints}, open(argv[3], "w"))
    print(f"hull seed: blob of {len(blob)} voxels ({count} blobs), floor {floor:.2f} m, height {top - floor:.2f} m (seed {height:.2f} m), "
          f"centre ({centre[0]:.2f}, {centre[1]:.2f}), yaw {argv[2]} deg -> {argv[3]}")


if __name__ == "__main__":
    main(sys.argv)
