#!/usr/bin/python3
"""How much a body clip's accuracy depends on where its track starts.

A tracker is chaotic: a change that helps on the frames where it acts moves the
rest of the clip onto another path, so one run per clip judges a change by a
coin's throw as much as by its merit. This script tracks every clip from
several starting frames F (each from the truth's joints of frame F, as
scripts/body-accuracy.sh does from frame 0) and reports each run's mean joint
error and truth-lost frames (mean error > 15 cm), the mean and standard
deviation over the starts, and the difference of two option sets run on the
same starts (paired: the same start, one option set against the other).

  /usr/bin/python3 scripts/start-spread.py --out DIR [--clips "walk run kick cmu131 cmu01"]
      [--starts "0 10 20 30"] [--track-args="ARGS"] [--against="ARGS"] [--auto-init] [--lowpass HZ]

DIR holds the clips prepared by `bash scripts/body-accuracy.sh --prepare-only --out DIR`
(DIR/<clip>/frames, truth.jsonl). --track-args: the option set measured;
--against: the option set it is compared with (default: none, the defaults;
give --against to compare two option sets; write --track-args="--x" with the = when
ARGS starts with a dash; `{clip}` in ARGS stands for the clip's folder DIR/<clip>, e.g.
--track-args="--cameras {clip}/cameras.json --silhouettes {clip}/silhouettes"). Runs go to
DIR/<clip>/spread/.
--auto-init: each run starts without --init (the body found from frame F's voxels,
docs/auto-init.md) instead of from the truth's joints. A clip directory needs only
frames/ and truth.jsonl, so the hulls of another route (e.g. `kcgmm silhouettes` +
`kcgmm carve` from colour images) can be measured too.
--lowpass HZ: each run is also measured low-passed after tracking (`kcgmm export
--to poses --lowpass HZ`, the zero-lag Butterworth of docs/export.md, at the truth's
capture rate): one more row per option set.
--init-frames N: the init holds the truth's joints of frames F..F+N-1 (JSON lines)
and each run gets --convention-frames N: the joint convention measured on those N
frames (default 1: frame F's joints alone).
Needs ./build/bin/kcgmm (or $KCGMM). About 1 s to 10 s a run on 2 cores.
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
K = os.environ.get("KCGMM", os.path.join(ROOT, "build", "bin", "kcgmm"))


def run(cmd):
    r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {shlex.join(cmd)}\n{r.stderr}")


def truth_record(path, frame):
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("frame") == frame:
                return r
    sys.exit(f"{path}: no truth record for frame {frame}")


def capture_rate(truth):
    with open(truth) as f:
        a, b = (json.loads(next(f)) for _ in range(2))
    if "time" not in a or "time" not in b or b["time"] <= a["time"]:
        sys.exit(f"{truth}: no \"time\" in its first two records: --lowpass needs the capture rate")
    return (b["frame"] - a["frame"]) / (b["time"] - a["time"])


def evaluate(truth, poses, ev):
    run([K, "eval", "--truth", truth, "--poses", poses, "--relative-to", "pelvis", "--json", "--out", ev])
    r = json.load(open(ev))
    return 100 * r["joint_error"]["mean"], r["lost_frames"]


def track(clip_dir, start, args, tag, auto, lowpass, init_frames=1):
    """[(mean cm, truth-lost)] of the run, and low-passed when lowpass > 0."""
    out = os.path.join(clip_dir, "spread", f"{tag}-{'auto' if auto else 'joints'}-from-{start}")
    os.makedirs(out, exist_ok=True)
    truth = os.path.join(clip_dir, "truth.jsonl")
    init = []
    if not auto:
        path = os.path.join(out, "init.json")
        with open(path, "w") as f:
            for k in range(init_frames):
                t = truth_record(truth, start + k)
                json.dump({"schema": "kcgmm.pose/1", "frame": start + k, "joints": t["joints"]}, f)
                f.write("\n")
        init = ["--init", path]
        if init_frames > 1:
            init += ["--convention-frames", str(init_frames)]
    poses = os.path.join(out, "poses.jsonl")
    run([K, "track", "--force", "--model", "body", "--frames", os.path.join(clip_dir, "frames"), *init,
         "--first", str(start), "--out", poses, "-q", *shlex.split(args.replace("{clip}", clip_dir))])
    results = [evaluate(truth, poses, os.path.join(out, "eval.json"))]
    if lowpass > 0:
        low = os.path.join(out, "poses-lowpass.jsonl")
        run([K, "export", "--poses", poses, "--to", "poses", "--lowpass", f"{lowpass:g}", "--fps",
             f"{capture_rate(truth):.9g}", "--out", low, "--force", "-q"])
        results.append(evaluate(truth, low, os.path.join(out, "eval-lowpass.json")))
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--clips", default="walk run kick cmu131 cmu01")
    ap.add_argument("--starts", default="0 10 20 30")
    ap.add_argument("--track-args", default="")
    ap.add_argument("--against", default=None)
    ap.add_argument("--auto-init", action="store_true")
    ap.add_argument("--lowpass", type=float, default=0.0)
    ap.add_argument("--init-frames", type=int, default=1)
    a = ap.parse_args()
    if not os.access(K, os.X_OK):
        sys.exit(f"{K} not found: run bash scripts/build.sh first")
    starts = [int(s) for s in a.starts.split()]
    sets = [("measured", a.track_args)] + ([("against", a.against)] if a.against is not None else [])
    print(f"start: {'auto-init on frame F' if a.auto_init else 'the truth joints of frame F'}; track args: measured "
          f"{a.track_args!r}" + (f", against {a.against!r}" if a.against is not None else ""))
    print()
    head = " | ".join(f"from {s}" for s in starts)
    print(f"| clip | options | {head} | mean ± sd (cm) | lost, summed |")
    print("|---|---|" + "---|" * len(starts) + "---|---|")
    diffs = []
    for clip in a.clips.split():
        d = os.path.join(a.out, clip)
        if not os.path.isdir(os.path.join(d, "frames")):
            sys.exit(f"{d}/frames not found: bash scripts/body-accuracy.sh --prepare-only --out {a.out}")
        results = {}
        for tag, args in sets:
            runs = [track(d, s, args, tag, a.auto_init, a.lowpass, a.init_frames) for s in starts]
            results[tag] = [r[0] for r in runs]
            rows = [(tag, results[tag])]
            if a.lowpass > 0:
                rows.append((f"{tag}, low-passed {a.lowpass:g} Hz", [r[1] for r in runs]))
            for name, row in rows:
                means = [m for m, _ in row]
                cells = " | ".join(f"{m:.2f} ({lost})" for m, lost in row)
                sd = statistics.stdev(means) if len(means) > 1 else 0.0
                print(f"| {clip} | {name} | {cells} | {statistics.mean(means):.2f} ± {sd:.2f} | "
                      f"{sum(lost for _, lost in row)} |", flush=True)
        if "against" in results:
            diffs += [m - n for (m, _), (n, _) in zip(results["measured"], results["against"])]
    if diffs:
        better = sum(1 for x in diffs if x < -0.005)
        worse = sum(1 for x in diffs if x > 0.005)
        sd = statistics.stdev(diffs) if len(diffs) > 1 else 0.0
        print()
        print(f"measured − against, paired over {len(diffs)} runs: mean {statistics.mean(diffs):+.3f} cm "
              f"(sd {sd:.3f}); {better} better, {worse} worse, {len(diffs) - better - worse} within 0.005 cm")


if __name__ == "__main__":
    main()
