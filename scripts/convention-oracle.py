#!/usr/bin/python3
"""What a perfect joint convention would give a run: an oracle with the truth.

    /usr/bin/python3 scripts/convention-oracle.py TRUTH.jsonl POSES.jsonl [--sides]

For each reported joint, its error (truth - estimate) is expressed in the frame
of the segment it moves with (the tail segment of a joint; the torso for the
pelvis and thorax sites, the head for the head), the median over the run's
frames is taken as a constant offset, and that offset is taken off every frame.
Prints the mean joint error before and after, and with --sides each left
joint's median offset beside its right one's mirrored (x negated: the body
models' left-right axis in every segment's frame) and how far apart they are:
what pooling the two sides (--convention-sides pooled, the default) assumes
equal. The tracker measures its
convention on one frame without truth, or on the first N of an init of
several frames' joints (--convention-frames; docs/measurements.md, "A torso in
two parts (not kept), and what the joint convention leaves"); this shows what
is left.
"""
import json
import sys

import numpy as np

SEGMENT = {"pelvis": "torso", "thorax": "torso", "head": "head"}
for side in ("left", "right"):
    SEGMENT.update({f"{side}_shoulder": f"{side}_upper_arm", f"{side}_elbow": f"{side}_lower_arm",
                    f"{side}_wrist": f"{side}_hand", f"{side}_hip": f"{side}_thigh",
                    f"{side}_knee": f"{side}_shin", f"{side}_ankle": f"{side}_foot"})


def records(path):
    with open(path) as f:
        return {r["frame"]: r for r in (json.loads(line) for line in f if line.strip())}


def main():
    args = [a for a in sys.argv[1:] if a != "--sides"]
    sides = len(args) != len(sys.argv) - 1
    if len(args) != 2:
        sys.exit(__doc__)
    truth, poses = records(args[0]), records(args[1])
    frames = [f for f in sorted(poses) if f in truth]
    if not frames:
        sys.exit(f"{args[1]}: no frame in common with {args[0]}")
    joints = [j for j in truth[frames[0]]["joints"] if j in poses[frames[0]]["joints"] and j in SEGMENT]
    before, after, offsets = [], [], {}
    for j in joints:
        s = SEGMENT[j]
        R = [np.array(poses[f]["segments"][s]["rotation"]).reshape(3, 3) for f in frames]
        E = [np.array(truth[f]["joints"][j]) - np.array(poses[f]["joints"][j]) for f in frames]
        offset = np.median([Rf.T @ e for Rf, e in zip(R, E)], axis=0)
        offsets[j] = offset
        before.append(np.mean([np.linalg.norm(e) for e in E]))
        after.append(np.mean([np.linalg.norm(e - Rf @ offset) for Rf, e in zip(R, E)]))
    print(f"{args[1]}: {len(frames)} frames, {len(joints)} joints: mean joint error "
          f"{100 * np.mean(before):.2f} cm, with each joint's median offset in its segment's frame taken off "
          f"{100 * np.mean(after):.2f} cm")
    if sides:
        cm = lambda v: " ".join(f"{100 * x:+.1f}" for x in v)
        for j in sorted(offsets):
            other = "right_" + j[len("left_"):]
            if not j.startswith("left_") or other not in offsets:
                continue
            mirrored = offsets[other] * np.array([-1.0, 1.0, 1.0])
            print(f"  {j[len('left_'):]:9s} left {cm(offsets[j])}, right mirrored {cm(mirrored)} cm: "
                  f"{100 * np.linalg.norm(offsets[j] - mirrored):.1f} cm apart")


if __name__ == "__main__":
    main()
