#!/usr/bin/python3
"""Measures the tracker's "lost" rule (src/track/quality.cpp) against truth-lost frames.

Truth-lost: kcgmm eval's per-frame mean joint error > 15 cm. The tracker's flag
uses no truth: the share of voxels within 3 sigma of some segment ("explained")
and how far a joint is bent beyond its range of motion, as the displacement of
its segment's end ("limit"; quality.hpp).

Runs that lose track on purpose, per clip (the body clips of
scripts/body-accuracy.sh, carved at 2 cm, and the shared capture sample):
  normal   - from the frame-0 joints (default options)
  turned   - the frame-0 joints turned 180 degrees about the vertical (pelvis)
  swapped  - the frame-0 joints with the left and right arm swapped (track finds
             the exchange in the init's joints and tracks from them renamed back:
             initialize.hpp, exchanged_sides)
  swapped-as-given - the same init kept as given (--init-as-given): the arms
             start on the wrong sides and only the recovery can bring them back
  nolimits - the turned start with --joint-limit-sigma 0 (not in the default
             --scenarios: with the limits off, a limit criterion is trivially right)
Every run writes its poses with quality blocks; the script reads them and the
eval's per-frame errors, then
  1. sweeps the rule's two thresholds (min_explained, max_limit_displacement;
     with --sweep-support also min_support, which the default leaves off) on
     the TUNE clips and picks the one with the best Youden index J = TPR - FPR
     (ties: the first found), which, unlike F1, does not reward flagging every
     frame when most tuning frames are lost,
  2. reports precision and recall with counts of that frozen rule, and of the
     library's default rule, on the HOLD-OUT clips (never used to tune).

  /usr/bin/python3 scripts/lost-rule.py [--out DIR] [--tune "walk run"] [--hold-out "kick cmu131 cmu01 capture"]
         [--count N] [--track-args "..."] [--sweep-support]

Needs ./build/bin/kcgmm. Reuses DIR/<clip>/frames from an earlier run (or from
scripts/body-accuracy.sh --out DIR). Takes about a minute per clip and scenario
on 2 cores.
"""
import argparse
import itertools
import json
import math
import os
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
K = os.environ.get("KCGMM", os.path.join(ROOT, "build/bin/kcgmm"))
M = os.path.join(ROOT, "data/mocap")
CLIPS = {
    "walk": (f"{M}/bandai-namco/dataset-2_walk_normal_001.bvh", []),
    "run": (f"{M}/bandai-namco/dataset-2_run_normal_001.bvh", []),
    "kick": (f"{M}/bandai-namco/dataset-1_kick_normal_001.bvh", []),
    "cmu131": (f"{M}/cmu/131_02.bvh", []),
    "cmu01": (f"{M}/cmu/01_01.bvh", ["--first", "1"]),
}
ARMS = ("shoulder", "elbow", "wrist", "hand", "hand_tip", "finger")
LOST_M = 0.15


def run(cmd):
    r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {shlex.join(cmd)}\n{r.stderr}")
    return r.stdout


def prepare(clip, out):
    """Frames, truth and the frame-0 joints of a clip: (frames dir, truth file, init joints)."""
    d = os.path.join(out, clip)
    if clip == "capture":
        cs = os.path.join(ROOT, "data/capture-sample")
        frames = os.path.join(d, "frames")
        if not os.path.isdir(frames):
            os.makedirs(d, exist_ok=True)
            run([K, "carve", "--cameras", f"{cs}/cameras.json", "--silhouettes", f"{cs}/silhouettes", "--voxel-size", "0.02",
                 "--out", frames, "--quiet"])
        joints = json.load(open(f"{cs}/init_joints.json"))["joints"]
        return frames, f"{cs}/truth.jsonl", joints
    if not os.path.isfile(os.path.join(d, "carve.txt")):
        bvh, extra = CLIPS[clip]
        run([K, "synth", "body", "--motion", bvh, "--out", d, "--no-images", "-q", *extra])
        carve = run([K, "carve", "--cameras", f"{d}/cameras.json", "--silhouettes", f"{d}/silhouettes", "--voxel-size", "0.02",
                     "--out", f"{d}/frames", "--quiet"])
        open(os.path.join(d, "carve.txt"), "w").write(carve)
    init = json.load(open(os.path.join(d, "init.json")))
    return os.path.join(d, "frames"), os.path.join(d, "truth.jsonl"), init["joints"]


def turned(joints):
    px, py = joints["pelvis"][0], joints["pelvis"][1]
    return {n: [2 * px - p[0], 2 * py - p[1], p[2]] for n, p in joints.items()}


def swapped(joints):
    out = dict(joints)
    for n, p in joints.items():
        for side, other in (("left_", "right_"), ("right_", "left_")):
            if n.startswith(side) and any(n[len(side):].startswith(a) for a in ARMS):
                out[other + n[len(side):]] = p
    return out


SCENARIOS = {
    "normal": (lambda j: j, []),
    "turned": (turned, []),
    "swapped": (swapped, []),
    "nolimits": (turned, ["--joint-limit-sigma", "0"]),
    "swapped-as-given": (swapped, ["--init-as-given"]),
}


def track(clip, scenario, out, count, track_args):
    frames, truth, joints = prepare(clip, out)
    d = os.path.join(out, clip, "lost-rule", scenario)
    os.makedirs(d, exist_ok=True)
    make_init, extra = SCENARIOS[scenario]
    init = os.path.join(d, "init.json")
    json.dump({"frame": 0, "joints": make_init(joints)}, open(init, "w"))
    poses = os.path.join(d, "poses.jsonl")
    first = CLIPS.get(clip, (None, []))[1]
    args = shlex.split(track_args)
    force = [] if "--force" in args else ["--force"]  # a re-run replaces the scenario's poses
    cmd = [K, "track", "--model", "body", "--frames", frames, "--init", init, "--out", poses, "-q", *force,
           *extra, *args]
    if count:
        cmd += ["--count", str(count)]
    run(cmd)
    run([K, "eval", "--truth", truth, "--poses", poses, "--json", "--out", os.path.join(d, "eval.json")])
    ev = json.load(open(os.path.join(d, "eval.json")))
    errors = dict(zip(ev["frames"]["evaluated_list"], ev["per_frame_joint_error"]))
    rows = []
    for line in open(poses):
        r = json.loads(line)
        if r["frame"] not in errors or "quality" not in r:
            continue
        q = r["quality"]
        # The least supported segment among those the rule would judge
        # (LostRule::min_expected_points, 10 by default): its points / expected.
        shares = [v["points"] / v["expected"] for v in q.get("support", {}).values() if v.get("expected", 0) >= 10]
        rows.append({"error": errors[r["frame"]], "explained": q.get("explained", 0.0),
                     "flag": q["lost"],
                     "limit": q.get("limit", {}).get("displacement", 0.0),
                     "support": min(shares) if shares else math.inf})
    return rows


def score(rows, flag):
    tp = sum(1 for r in rows if flag(r) and r["error"] > LOST_M)
    fp = sum(1 for r in rows if flag(r) and r["error"] <= LOST_M)
    fn = sum(1 for r in rows if not flag(r) and r["error"] > LOST_M)
    tn = len(rows) - tp - fp - fn
    precision = tp / (tp + fp) if tp + fp else float("nan")
    recall = tp / (tp + fn) if tp + fn else float("nan")
    f1 = 2 * tp / (2 * tp + fp + fn) if tp else 0.0
    j = (tp / (tp + fn) if tp + fn else 0.0) - (fp / (fp + tn) if fp + tn else 0.0)
    return dict(tp=tp, fp=fp, fn=fn, tn=tn, precision=precision, recall=recall, f1=f1, j=j)


def line(name, s):
    return (f"| {name} | {s['tp'] + s['fn']} | {s['tp'] + s['fp']} | {s['tp']} | {s['fp']} | {s['fn']} | {s['tn']} | "
            f"{s['precision']:.3f} | {s['recall']:.3f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="lost-rule")
    ap.add_argument("--tune", default="walk run")
    ap.add_argument("--hold-out", default="kick cmu131 cmu01 capture")
    ap.add_argument("--scenarios", default="normal turned swapped")
    ap.add_argument("--count", type=int, default=0, help="frames per run (0: all)")
    ap.add_argument("--track-args", default="")
    ap.add_argument("--sweep-support", action="store_true",
                    help="also sweep LostRule::min_support (the least supported segment's share of its expected "
                         "points, segments expected to hold >= 10), which the default rule leaves off")
    a = ap.parse_args()
    if not os.access(K, os.X_OK):
        sys.exit(f"{K} not found: build kcgmm first (bash scripts/build.sh)")
    data = {}
    for clip in a.tune.split() + a.hold_out.split():
        for scenario in a.scenarios.split():
            data[(clip, scenario)] = track(clip, scenario, a.out, a.count, a.track_args)
            rows = data[(clip, scenario)]
            print(f"{clip:8s} {scenario:9s} {len(rows):4d} frames, {sum(r['error'] > LOST_M for r in rows):4d} "
                  f"truth-lost, {sum(r['flag'] for r in rows):4d} flagged", file=sys.stderr)
    tune = [r for (c, _), rows in data.items() if c in a.tune.split() for r in rows]
    hold = [r for (c, _), rows in data.items() if c in a.hold_out.split() for r in rows]
    best = None
    supports = [0.0, 0.05, 0.1, 0.2, 0.3] if a.sweep_support else [0.0]
    for e, d, m in itertools.product([0.0, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9],
                                     [math.inf, 0.05, 0.08, 0.1, 0.12, 0.15, 0.2, 0.25, 0.3], supports):
        sc = score(tune, lambda r: r["explained"] < e or r["limit"] > d or r["support"] < m)
        if best is None or sc["j"] > best[3]["j"] + 1e-12:
            best = (e, d, m, sc)
    e, d, m, _ = best
    frozen = lambda r: r["explained"] < e or r["limit"] > d or r["support"] < m  # noqa: E731
    if not any(r["error"] > LOST_M for r in tune):
        # Nothing to tell apart: every rule scores J = 0, and the sweep's first
        # (flag nothing) would be printed as if it had been chosen.
        print(f"\nno truth-lost frame on the tune clips ({a.tune}): no rule is frozen; the rows below score "
              f"the first one tried (explained < {e}, limit > {d} m), which flags nothing\n")
    else:
        support = f" or a segment holds < {m} of its expected points" if a.sweep_support else ""
        print(f"\nfrozen on {a.tune}: lost when explained < {e} or a joint's limit displacement > {d} m{support}\n")
    print("| frames of | truth-lost | flagged | TP | FP | FN | TN | precision | recall |")
    print("|---|---|---|---|---|---|---|---|---|")
    print(line(f"tune ({a.tune}), frozen rule", score(tune, frozen)))
    print(line(f"hold-out ({a.hold_out}), frozen rule", score(hold, frozen)))
    print(line(f"tune, the run's own flags", score(tune, lambda r: r["flag"])))
    print(line(f"hold-out, the run's own flags", score(hold, lambda r: r["flag"])))
    for clip in a.hold_out.split():
        rows = [r for (c, _), rr in data.items() if c == clip for r in rr]
        print(line(f"  {clip}, frozen rule", score(rows, frozen)))


if __name__ == "__main__":
    main()
