#!/usr/bin/python3
"""Would a causal filter (for live output) help as the zero-lag low-pass does?

The zero-lag Butterworth of `kcgmm export --lowpass` needs the whole clip (it
runs backward too). A live run could only filter causally. This script applies
the One-Euro filter (Casiez et al. 2012: an exponential smoother whose cutoff
rises with the speed, fc = min_cutoff + beta * |velocity|) to every joint of
the runs `scripts/start-spread.py` left in DIR/<clip>/spread/measured-joints-from-F/,
and prints the mean joint error per clip against the truth, unfiltered and for
each (min_cutoff Hz, beta s/m) setting; the derivative's cutoff is 1 Hz.

  /usr/bin/python3 scripts/causal-filter.py --out DIR [--clips "walk run kick cmu131 cmu01"]
      [--starts "0 10 20 30"]

Needs only numpy. Errors are plain Euclidean joint distances over the joints
both files name (start-spread.py's eval adds --relative-to pelvis, which leaves
these means the same to 0.01 cm on the shared clips).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

SETTINGS = [(1, 0.5), (2, 0.5), (4, 0.5), (2, 2), (4, 2), (1, 5), (2, 5), (4, 5), (8, 5), (8, 20)]


def load(path):
    with open(path) as f:
        return {r["frame"]: r for r in (json.loads(line) for line in f if line.strip())}


def rate(truth):
    frames = sorted(truth)
    a, b = truth[frames[0]], truth[frames[1]]
    if "time" not in a or "time" not in b:
        sys.exit("the truth has no \"time\": no capture rate")
    return (b["frame"] - a["frame"]) / (b["time"] - a["time"])


def smoothing(cutoff, fs):
    tau = 1.0 / (2 * math.pi * cutoff)
    return 1.0 / (1.0 + tau * fs)


def one_euro(x, fs, min_cutoff, beta, d_cutoff=1.0):
    """x: frames x joints x 3 (m), filtered frame by frame from the first."""
    y = x.copy()
    velocity = np.zeros_like(x[0])
    for i in range(1, len(x)):
        a_d = smoothing(d_cutoff, fs)
        velocity = a_d * (x[i] - y[i - 1]) * fs + (1 - a_d) * velocity
        cutoff = min_cutoff + beta * np.linalg.norm(velocity, axis=-1, keepdims=True)
        a = smoothing(cutoff, fs)
        y[i] = a * x[i] + (1 - a) * y[i - 1]
    return y


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--clips", default="walk run kick cmu131 cmu01")
    ap.add_argument("--starts", default="0 10 20 30")
    a = ap.parse_args()
    head = " | ".join(f"{c} Hz, beta {b}" for c, b in SETTINGS)
    print(f"| clip | unfiltered | {head} |")
    print("|---|---|" + "---|" * len(SETTINGS))
    means = []
    for clip in a.clips.split():
        truth = load(os.path.join(a.out, clip, "truth.jsonl"))
        fs = rate(truth)
        per_start = []
        for s in a.starts.split():
            path = os.path.join(a.out, clip, "spread", f"measured-joints-from-{s}", "poses.jsonl")
            if not os.path.isfile(path):
                sys.exit(f"{path} not found: run scripts/start-spread.py --out {a.out} first")
            est = load(path)
            frames = sorted(f for f in est if f in truth)
            names = [n for n in truth[frames[0]]["joints"] if n in est[frames[0]]["joints"]]
            x = np.array([[est[f]["joints"][n] for n in names] for f in frames])
            t = np.array([[truth[f]["joints"][n] for n in names] for f in frames])
            runs = [x] + [one_euro(x, fs, c, b) for c, b in SETTINGS]
            per_start.append([100 * np.linalg.norm(r - t, axis=2).mean() for r in runs])
        row = np.mean(per_start, axis=0)
        means.append(row)
        print(f"| {clip} | " + " | ".join(f"{v:.2f}" for v in row) + " |")
    print("| mean | " + " | ".join(f"{v:.2f}" for v in np.mean(means, axis=0)) + " |")


if __name__ == "__main__":
    main()
