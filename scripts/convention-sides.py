#!/usr/bin/python3
"""How far apart one frame's joint-convention offsets are on the two sides.

    /usr/bin/python3 scripts/convention-sides.py --out D [--clips "walk run kick cmu131 cmu01"]
        [--starts "0 10 20 30"]

For each clip and start F (the inits that scripts/start-spread.py wrote in
D/<clip>/spread/measured-joints-from-F/init.json), fits frame F alone with
`kcgmm track --convention-sides own --count 1`, reads the offsets its stderr
line prints (in the first segment's frame, cm), and prints per joint how far
the left offset is from the right one mirrored (x negated): what
`--convention-sides pooled` averages away (docs/measurements.md, "Left and
right pooled"). Needs ./build/bin/kcgmm (or $KCGMM).
"""
import argparse
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
K = os.environ.get("KCGMM", os.path.join(ROOT, "build", "bin", "kcgmm"))
PAIRS = ["shoulder", "elbow", "wrist", "hip", "knee", "ankle"]


def offsets(clip_dir, start):
    init = os.path.join(clip_dir, "spread", f"measured-joints-from-{start}", "init.json")
    if not os.path.exists(init):
        sys.exit(f"{init}: missing (run scripts/start-spread.py --out D first)")
    out = os.path.join(clip_dir, "spread", "convention-sides.jsonl")
    r = subprocess.run([K, "track", "--model", "body", "--frames", os.path.join(clip_dir, "frames"), "--init", init,
                        "--first", str(start), "--count", "1", "--convention-sides", "own", "--out", out, "--force"],
                       cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"kcgmm track failed on {init}:\n{r.stderr}")
    line = next((l for l in r.stderr.splitlines() if "joint convention from the init" in l), "")
    found = {m.group(1): [float(x) for x in m.group(2).split()]
             for m in re.finditer(r"(\w+) [\d.]+ cm \([\w/]+: ([-+\d. ]+)\)", line)}
    if not found:
        sys.exit(f"{init}: no offsets in the convention line: {line}")
    return found


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--clips", default="walk run kick cmu131 cmu01")
    p.add_argument("--starts", default="0 10 20 30")
    a = p.parse_args()
    print("| clip | start | " + " | ".join(PAIRS) + " |")
    print("|---|---|" + "---|" * len(PAIRS))
    for clip in a.clips.split():
        for start in a.starts.split():
            o = offsets(os.path.join(a.out, clip), int(start))
            cells = []
            for j in PAIRS:
                left, right = o.get("left_" + j), o.get("right_" + j)
                if left is None or right is None:
                    cells.append("-")
                    continue
                d = [left[0] + right[0], left[1] - right[1], left[2] - right[2]]  # left - mirrored right
                cells.append(f"{sum(x * x for x in d) ** 0.5:.1f}")
            print(f"| {clip} | {start} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
