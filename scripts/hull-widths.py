#!/usr/bin/python3
"""Per-segment widths of the visual hull, an experiment for issue 11 item 7 (not in the tracker).

A carved hull is wider than the body. Each segment's hull is wider by a different amount: a voxel
on every side, and ghost volumes in front of and behind the torso. The model's segments have the
widths of the body the model was derived from. This script measures each segment's spread across
its long axis in a tracked run. For the run's first N records, one E-step of the model at the
record's pose (kcgmm.e_step) gives each point's responsibilities. From them the script takes each
segment's responsibility-weighted second moments in the segment's own frame, summed over the
frames, and their ratio of standard deviations to the model's (second_moments). It prints the
ratios and writes a copy of the model file with each cylinder's radii scaled by its ratios across
the axis, clamped to [1, 1.6] (a radius: the mean of the two ratios). Ellipsoids and lengths are
left alone. Track with the copy through KCGMM_MODEL_DIR=DIR. The estimate is one E-step of the
narrower model, so it is low.

  /usr/bin/python3 scripts/hull-widths.py --poses RUN/poses.jsonl --out DIR [--model models/body.yaml] [--frames 5]
      [--only "torso|thigh|shin"]
  KCGMM_MODEL_DIR=DIR build/bin/kcgmm track --model body --frames F --init init.json --out P

Needs the Python module (build/python, `bash scripts/build.sh`).
"""
import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "build", "python"))
import numpy as np  # noqa: E402
import kcgmm  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", required=True, help="a tracked run's poses.jsonl (records with 'source')")
    ap.add_argument("--model", default=os.path.join(ROOT, "models", "body.yaml"))
    ap.add_argument("--frames", type=int, default=5, help="records used, from the first")
    ap.add_argument("--out", required=True, help="folder for the widened copy of the model file")
    ap.add_argument("--max-scale", type=float, default=1.6)
    ap.add_argument("--only", default="", help="widen only the segments whose name matches this regular expression")
    ap.add_argument("--symmetric", action="store_true",
                    help="pool each left_/right_ pair's moments (a body is left-right symmetric)")
    a = ap.parse_args()

    model = kcgmm.load_model(a.model)
    names = model.segment_names
    moments = np.array([s["second_moments"] for s in model.segments])
    sums = np.zeros((len(names), 3))
    weights = np.zeros(len(names))
    records = kcgmm.read_poses(a.poses)[: a.frames]
    if not records:
        sys.exit(f"{a.poses}: no records")
    for record in records:
        pose = kcgmm.pose_from_record(model, record)
        points = kcgmm.read_frame(record["source"])
        x = points.to_numpy().astype(np.float64)
        responsibilities, _ = kcgmm.e_step(model, points, pose)
        for k in range(len(names)):
            w = responsibilities[:, k]
            local = (x - pose.centers[k]) @ pose.rotations[k]  # R^T (x - c), row by row
            sums[k] += (w[:, None] * local**2).sum(axis=0)
            weights[k] += w.sum()
    if a.symmetric:
        for k, name in enumerate(names):
            if name.startswith("left_") and "right_" + name[5:] in names:
                j = names.index("right_" + name[5:])
                sums[k] = sums[j] = sums[k] + sums[j]
                weights[k] = weights[j] = weights[k] + weights[j]
                moments[k] = moments[j] = (moments[k] + moments[j]) / 2
    ratio = np.sqrt(sums / np.maximum(weights, 1e-12)[:, None] / moments)
    scale = np.clip(ratio, 1.0, a.max_scale)
    print(f"{len(records)} frames of {a.poses}; hull / model standard deviation per axis (x, y, z):")
    for k, name in enumerate(names):
        print(f"  {name:16s} {ratio[k][0]:.2f} {ratio[k][1]:.2f} {ratio[k][2]:.2f}")

    cylinder = re.compile(r"(\s*- \{name: )(\w+)(, shape: \{type: cylinder, axis: z, length: [0-9.]+, )"
                          r"(radius|radii): ([^}]+)\}\}(.*)")
    lines = []
    for line in open(a.model).read().splitlines():
        m = cylinder.match(line)
        if m and m.group(2) in names and re.search(a.only, m.group(2)):
            k = names.index(m.group(2))
            if m.group(4) == "radius":
                radius = float(m.group(5)) * (scale[k][0] + scale[k][1]) / 2
                line = f"{m.group(1)}{m.group(2)}{m.group(3)}radius: {radius:.4f}}}}}{m.group(6)}"
            else:
                rx, ry = (float(v) for v in m.group(5).strip("[] ").split(","))
                line = (f"{m.group(1)}{m.group(2)}{m.group(3)}radii: [{rx * scale[k][0]:.4f}, "
                        f"{ry * scale[k][1]:.4f}]}}}}{m.group(6)}")
        lines.append(line)
    os.makedirs(a.out, exist_ok=True)
    out = os.path.join(a.out, os.path.basename(a.model))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"-> {out}")


if __name__ == "__main__":
    main()
