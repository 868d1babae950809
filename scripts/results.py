#!/usr/bin/python3
"""The README's "Results at a glance", measured again by one command.

Runs the benchmark scripts with the arguments the README's figures were made
with, in one output folder, and prints one Markdown report:

  1. body clips (scripts/body-accuracy.sh: synthesised, carved at 2 cm, tracked
     from frame 0's joints), then four starting frames per clip from their joints
     and without --init (scripts/start-spread.py), and the target's mean; the
     four starts without --init again with the body's height given (--subject-height);
     the same runs low-passed after tracking (`kcgmm export --to poses --lowpass 6`);
  2. wrong starts with --recovery (scripts/lost-rule.py: the right start, turned
     180 deg, arms swapped, arms swapped and kept as given; 100 frames each), and
     the lost flag's precision and recall on the right and turned starts without
     the recovery (which lose track; at most 300 frames each);
  3. the shared capture sample (from its joints: lost-rule's right start; without
     --init: `kcgmm track` on its hull), the walk from colour images through
     `kcgmm pipeline` without --init, and the real footage's flagged frames
     (scripts/real-footage.sh, median masks, SEEDED=0);
  4. the hand (scripts/hand-accuracy.sh), verbatim.

  /usr/bin/python3 scripts/results.py --out DIR [--skip "hand real"]

DIR keeps every run's files; a second run reuses the synthesised and carved
clips (DIR/ba, DIR/img) and tracks again. About 8 minutes on 2 cores (the first
run longer: it synthesises and carves the five clips). Needs ./build/bin/kcgmm
(bash scripts/build.sh), or KCGMM=path. Frames/s are the tracking loop's own
rate from frame 0's joints, on whatever else the machine is doing: compare only
within one sitting.
"""
import argparse
import json
import os
import re
import shlex
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
K = os.environ.get("KCGMM", os.path.join(ROOT, "build/bin/kcgmm"))
PY = "/usr/bin/python3"
CLIPS = ["walk", "run", "kick", "cmu131", "cmu01"]
LABEL = {"walk": "Bandai walk", "run": "Bandai run", "kick": "Bandai kick", "cmu131": "CMU 131_02",
         "cmu01": "CMU 01_01 (jumps, turns)"}
STARTS = [0, 10, 20, 30]
LOWPASS_HZ = 6  # the export's zero-lag Butterworth; 6 Hz is Pose2Sim's and biomechanics' usual cutoff
HEIGHT = 1.67  # m: the rendered MakeHuman body's standing height (the body model's rest height)
SCENARIOS = ["normal", "turned", "swapped", "swapped-as-given"]
LOST_M = 0.15


def run(cmd, env=None):
    """Runs cmd from the repository root; its stdout, or exits naming it."""
    r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       env={**os.environ, **(env or {}), "KCGMM": K})
    if r.returncode != 0:
        sys.exit(f"results.py: failed ({r.returncode}): {shlex.join(cmd)}\n{r.stderr[-3000:]}")
    return r.stdout


def evaluation(path):
    return json.load(open(path))


def mean_cm(ev):
    return 100 * ev["joint_error"]["mean"]


def body(out):
    ba = os.path.join(out, "ba")
    run(["bash", "scripts/body-accuracy.sh", "--reuse", "--out", ba])
    run([PY, "scripts/start-spread.py", "--out", ba, "--lowpass", str(LOWPASS_HZ)])
    run([PY, "scripts/start-spread.py", "--out", ba, "--auto-init", "--lowpass", str(LOWPASS_HZ)])
    print("## Body clips: 4 cameras, 2 cm voxels, the `body` model\n")
    print("From frame 0's joints: one run (cm, truth-lost frames, frames the tracker flags). Four starts: "
          f"from frames {', '.join(map(str, STARTS))}, each tracked to the clip's end; the mean of the four runs' "
          "mean joint errors (truth-lost frames summed). Truth-lost: mean joint error > 15 cm.\n")
    print("| clip | frames | from frame 0's joints | flagged | four starts from their joints | "
          "four starts without `--init` | loop frames/s |")
    print("|---|---|---|---|---|---|---|")
    spread_means, frame0_means = [], []
    low_cells, low_means = {"joints": [], "auto": []}, {"joints": [], "auto": []}
    for clip in CLIPS:
        d = os.path.join(ba, clip)
        ev = evaluation(os.path.join(d, "eval.json"))
        frame0_means.append(mean_cm(ev))
        log = open(os.path.join(d, "track.log"), errors="replace").read()
        m = re.search(r"frames, mean objective .*\(([0-9.]+) frames/s\)", log)
        cells = []
        for kind in ("joints", "auto"):
            runs = [evaluation(os.path.join(d, "spread", f"measured-{kind}-from-{s}", "eval.json")) for s in STARTS]
            means = [mean_cm(r) for r in runs]
            if kind == "joints":
                spread_means.append(statistics.mean(means))
            cells.append(f"{statistics.mean(means):.2f} ({sum(r['lost_frames'] for r in runs)})")
            low = [evaluation(os.path.join(d, "spread", f"measured-{kind}-from-{s}", "eval-lowpass.json"))
                   for s in STARTS]
            low_means[kind].append(statistics.mean(mean_cm(r) for r in low))
            low_cells[kind].append(f"{LABEL[clip]} {low_means[kind][-1]:.2f} ({sum(r['lost_frames'] for r in low)})")
        flags = ev.get("lost_flags") or {}
        print(f"| {LABEL[clip]} | {ev['frames']['evaluated']} | {mean_cm(ev):.2f} ({ev['lost_frames']}) | "
              f"{len(flags.get('flagged_list', []))} | {cells[0]} | {cells[1]} | {m.group(1) if m else '-'} |")
    print(f"\nThe target (below 3 cm on the rendered clips from their joints), the mean of the five four-start "
          f"means: **{statistics.mean(spread_means):.2f} cm** (of the five runs from frame 0's joints alone: "
          f"{statistics.mean(frame0_means):.2f} cm).\n")
    print(f"The same runs low-passed after tracking (`kcgmm export --to poses --lowpass {LOWPASS_HZ}`: zero-lag "
          f"Butterworth, order 4, {LOWPASS_HZ} Hz): four starts from their joints "
          f"{', '.join(low_cells['joints'])}; mean **{statistics.mean(low_means['joints']):.2f} cm**. Without "
          f"`--init`: {', '.join(low_cells['auto'])}; mean {statistics.mean(low_means['auto']):.2f} cm.\n")
    # Without --init but with the rendered body's standing height given (its
    # spread runs replace the ones read above).
    run([PY, "scripts/start-spread.py", "--out", ba, "--auto-init", f"--track-args=--subject-height {HEIGHT}"])
    cells, means = [], []
    for clip in CLIPS:
        runs = [evaluation(os.path.join(ba, clip, "spread", f"measured-auto-from-{s}", "eval.json")) for s in STARTS]
        means.append(statistics.mean(mean_cm(r) for r in runs))
        cells.append(f"{LABEL[clip]} {means[-1]:.2f} ({sum(r['lost_frames'] for r in runs)})")
    print(f"Four starts without `--init` but with the body's standing height given (`--subject-height {HEIGHT}`, "
          f"the rendered body's): {', '.join(cells)}; mean {statistics.mean(means):.2f} cm.\n")
    return ba


def after(ev, first):
    """The largest per-frame mean joint error from frame `first` of the run on (cm)."""
    frames = ev["frames"]["evaluated_list"]
    start = frames[0] if frames else 0
    errors = [e for f, e in zip(frames, ev["per_frame_joint_error"]) if f - start >= first]
    return 100 * max(errors) if errors else float("nan")


def wrong_starts(ba):
    run([PY, "scripts/lost-rule.py", "--out", ba, "--tune", "run walk", "--hold-out", "kick cmu131 cmu01 capture",
         "--scenarios", " ".join(SCENARIOS), "--count", "100", "--track-args=--recovery"])
    print("## Wrong starts, with `--recovery`\n")
    print("100 frames from frame 0 (the capture sample: its 40), mean joint error in cm, and in brackets the "
          "largest frame's error from the run's 10th frame on. Turned: the init turned 180° about the vertical; "
          "swapped: its arms' left and right exchanged (found in the init's joints and taken back); as given: "
          "the swapped init kept with `--init-as-given`, left to the recovery.\n")
    print("| clip | right start | turned | swapped | swapped, as given | truth-lost |")
    print("|---|---|---|---|---|---|")
    for clip in CLIPS + ["capture"]:
        cells, lost = [], 0
        for s in SCENARIOS:
            ev = evaluation(os.path.join(ba, clip, "lost-rule", s, "eval.json"))
            lost += ev["lost_frames"]
            cells.append(f"{mean_cm(ev):.2f} ({after(ev, 10):.1f})")
        name = "capture sample" if clip == "capture" else LABEL[clip]
        print(f"| {name} | " + " | ".join(cells) + f" | {lost} |")
    print()


def lost_flag(out, ba):
    """The lost rule against truth on runs that lose track: the turned starts without the recovery."""
    lr = os.path.join(out, "lr")
    for clip in CLIPS + ["capture"]:  # the clips of DIR/ba, linked: lost-rule.py writes beside them
        os.makedirs(os.path.join(lr, clip), exist_ok=True)
        for name in ("frames", "truth.jsonl", "init.json", "carve.txt"):
            src, dst = os.path.join(ba, clip, name), os.path.join(lr, clip, name)
            if os.path.exists(src) and not os.path.lexists(dst):
                os.symlink(src, dst)
    table = run([PY, "scripts/lost-rule.py", "--out", lr, "--tune", "run walk", "--hold-out",
                 "kick cmu131 cmu01 capture", "--scenarios", "normal turned", "--count", "300",
                 "--track-args=--no-recovery"])
    print("## The lost flag against truth-lost frames\n")
    print("The records' `quality.lost` (the tracker's own rule, no truth) against truth-lost frames, on runs "
          "from the right start and from the init turned 180° with the recovery off (`--no-recovery`: they then lose track), at "
          "most 300 frames each (scripts/lost-rule.py: it also sweeps the rule's two thresholds on the tune clips "
          "and scores that frozen rule on the others; \"the run's own flags\" are the default rule's).\n")
    print(table.strip() + "\n")


def others(out, ba, skip):
    print("## The capture sample, the colour-image walk, the real footage\n")
    cs = os.path.join(ROOT, "data/capture-sample")
    auto = os.path.join(ba, "capture", "auto")
    os.makedirs(auto, exist_ok=True)
    run([K, "track", "--force", "--model", "body", "--frames", os.path.join(ba, "capture", "frames"), "--out",
         os.path.join(auto, "poses.jsonl"), "-q"])
    run([K, "eval", "--truth", f"{cs}/truth.jsonl", "--poses", os.path.join(auto, "poses.jsonl"), "--json", "--out",
         os.path.join(auto, "eval.json")])
    joints = evaluation(os.path.join(ba, "capture", "lost-rule", "normal", "eval.json"))
    ev = evaluation(os.path.join(auto, "eval.json"))
    print(f"- Capture sample (another tool's 4-camera exchange files, 40 frames): from its joints "
          f"{mean_cm(joints):.2f} cm ({joints['lost_frames']} truth-lost), without `--init` {mean_cm(ev):.2f} cm "
          f"({ev['lost_frames']} truth-lost).")
    img = os.path.join(out, "img")
    run(["bash", "scripts/body-accuracy.sh", "--images", "--auto-init", "--clips", "walk", "--reuse", "--out", img])
    walk = os.path.join(img, "walk-images")
    ev = evaluation(os.path.join(walk, "eval.json"))
    truth = os.path.join(walk, "capture", "truth.jsonl")
    with open(truth) as f:
        a, b = (json.loads(next(f)) for _ in range(2))
    rate = (b["frame"] - a["frame"]) / (b["time"] - a["time"])
    low = os.path.join(walk, "poses-lowpass.jsonl")
    run([K, "export", "--poses", os.path.join(walk, "poses.jsonl"), "--to", "poses", "--lowpass", str(LOWPASS_HZ),
         "--fps", f"{rate:.9g}", "--out", low, "--force", "-q"])
    run([K, "eval", "--truth", truth, "--poses", low, "--relative-to", "pelvis", "--json", "--out",
         os.path.join(walk, "eval-lowpass.json")])
    lev = evaluation(os.path.join(walk, "eval-lowpass.json"))
    print(f"- The walk from its colour images through `kcgmm pipeline` without `--init` ({ev['frames']['evaluated']} "
          f"frames): {mean_cm(ev):.2f} cm, {ev['lost_frames']} truth-lost; low-passed after tracking "
          f"({LOWPASS_HZ} Hz) {mean_cm(lev):.2f} cm, {lev['lost_frames']} truth-lost.")
    if "real" not in skip:
        rf = os.path.join(out, "rf")
        build = os.path.dirname(os.path.dirname(K))
        run(["bash", "scripts/real-footage.sh", build, rf], env={"SEEDED": "0"})
        records = [json.loads(line) for line in open(os.path.join(rf, "poses-median.jsonl")) if line.strip()]
        flagged = [r["frame"] for r in records if (r.get("quality") or {}).get("lost")]
        print(f"- Real footage (data/real-footage, median masks, without `--init`): {len(flagged)} of "
              f"{len(records)} frames flagged lost by the tracker (no truth).")
    print()


def hand(out):
    print("## Hand: synthetic, 0.5 cm voxels, from the frame-0 truth (scripts/hand-accuracy.sh)\n")
    lines = run(["bash", "scripts/hand-accuracy.sh", K, os.path.join(out, "hand")]).strip().splitlines()
    print("\n".join(lines[:1] + ["|---|---|---|---|---|---|---|"] + lines[1:]) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--skip", default="", help="any of: hand real")
    a = ap.parse_args()
    if not os.access(K, os.X_OK):
        sys.exit(f"{K} not found: run bash scripts/build.sh first")
    out = os.path.abspath(a.out)
    skip = a.skip.split()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True).stdout.strip()
    print(f"# kcgmm results ({commit or 'no git'}; `/usr/bin/python3 scripts/results.py --out {a.out}`)\n")
    ba = body(out)
    wrong_starts(ba)
    lost_flag(out, ba)
    others(out, ba, skip)
    if "hand" not in skip:
        hand(out)


if __name__ == "__main__":
    main()
