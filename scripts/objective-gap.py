#!/usr/bin/python3
"""Two tracked runs of the same frames, frame by frame: which one the objective prefers.

Prints, for every frame both poses files hold, each record's objective per point
(the penalised log-likelihood the tracker maximises, "objective" / "points") and
the difference A - B. With --truth, also each run's mean joint error against it
(the frame's mean over the joints both records and the truth name, cm). A
positive difference on frames where A is closer to the truth says the objective
could tell the two apart; how large it is, against the recovery's margin
(--recovery-min-gain, 0.05 nats per point), says whether a search would keep A.

  /usr/bin/python3 scripts/objective-gap.py A.jsonl B.jsonl [--truth T.jsonl] [--first F] [--count N]

The records must come from the same voxels (the same frames and points); the
objectives of runs with different models (another calibration, other widths)
differ by the model too.
"""
import argparse
import json
import math
import sys


def opened(path):
    try:
        return open(path)
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")


def records(path):
    out = {}
    with opened(path) as f:
        lines = f.read().splitlines()
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            if n == len(lines):  # an interrupted run's torn last line, as kcgmm's readers take it
                print(f"warning: {path}:{n}: a torn last line, left out", file=sys.stderr)
                continue
            sys.exit(f"{path}:{n}: not a JSON record (poses of kcgmm track, one JSON object a line)")
        if isinstance(r, dict) and "objective" in r and r.get("points") and "frame" in r:
            out[r["frame"]] = r
    if not out:
        sys.exit(f"{path}: no record with an \"objective\" and \"points\" (tracked poses of kcgmm track)")
    return out


def joint_error(record, truth):
    d = [math.dist(p, truth[n]) for n, p in record.get("joints", {}).items() if n in truth]
    return 100 * sum(d) / len(d) if d else math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--truth")
    ap.add_argument("--first", type=int, default=None)
    ap.add_argument("--count", type=int, default=None)
    o = ap.parse_args()
    a, b = records(o.a), records(o.b)
    truth = {}
    if o.truth:
        with opened(o.truth) as f:
            try:
                truth = {r["frame"]: r["joints"] for r in map(json.loads, filter(str.strip, f))}
            except (json.JSONDecodeError, KeyError, TypeError) as e:
                sys.exit(f"{o.truth}: not a truth file of kcgmm.pose/1 records with \"frame\" and \"joints\" ({e})")
    frames = sorted(set(a) & set(b))
    if o.first is not None:
        frames = [f for f in frames if f >= o.first]
    if o.count is not None:
        frames = frames[:o.count]
    if not frames:
        sys.exit(f"no frame in both {o.a} and {o.b}")
    head = "| frame | A nats/pt | B nats/pt | A - B |" + (" A cm | B cm |" if truth else "")
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    gaps = []
    for f in frames:
        pa, pb = a[f]["objective"] / a[f]["points"], b[f]["objective"] / b[f]["points"]
        gaps.append(pa - pb)
        row = f"| {f} | {pa:.4f} | {pb:.4f} | {pa - pb:+.4f} |"
        if truth:
            t = truth.get(f, {})
            row += f" {joint_error(a[f], t):.2f} | {joint_error(b[f], t):.2f} |"
        print(row)
    print(f"\n{len(frames)} frames: A - B mean {sum(gaps) / len(gaps):+.4f} nats per point, "
          f"min {min(gaps):+.4f}, max {max(gaps):+.4f}; A better on {sum(g > 0 for g in gaps)}")


if __name__ == "__main__":
    main()
