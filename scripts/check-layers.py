#!/usr/bin/python3
"""The layer check of docs/architecture.md (issue 10): io is the ground floor.

Follows every #include of src/ and include/ transitively, starting from each
file of the io layer (src/io/* and the public io headers below), and fails when
one of them reaches, directly or through any chain of project headers, a file of
a higher layer (fit, track, eval, report, export, carve, synth, mocap, batch, pipeline,
the apps). io may include io, model (the model, pose and rotation types) and the
error hierarchy; system and third-party headers are not followed.

    /usr/bin/python3 scripts/check-layers.py [ROOT]     # exit 1 and the chains on a violation
    /usr/bin/python3 scripts/check-layers.py --self-test
        runs the check on a temporary copy of src/ and include/, once as is
        (must pass) and once with an upward include planted in a public io
        header through a second file (must fail, naming the chain).

Every public header must be listed in PUBLIC_LAYER: a new one fails the check
until it is given its layer.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

# The layer of each public header: the folder of src/ that implements it.
PUBLIC_LAYER = {
    "error.hpp": "io", "progress.hpp": "io", "frames.hpp": "io", "points.hpp": "io", "poses.hpp": "io", "voxel_grid.hpp": "io",
    "stream.hpp": "io",
    "model.hpp": "model", "model_file.hpp": "model", "pose.hpp": "model", "rotation.hpp": "model",
    "kinematics.hpp": "model",
    "fit.hpp": "fit", "benchmark.hpp": "fit",
    "track.hpp": "track", "quality.hpp": "track", "initialize.hpp": "track", "auto_init.hpp": "track",
    "resume.hpp": "track", "joint_convention.hpp": "track",
    "eval.hpp": "eval",
    "report.hpp": "report", "render.hpp": "report", "overlay.hpp": "report",
    "export.hpp": "export", "c3d.hpp": "export",
    "camera.hpp": "carve", "camera_files.hpp": "carve", "carve.hpp": "carve", "footage.hpp": "carve",
    "image.hpp": "carve", "seeded_segmentation.hpp": "carve", "silhouette.hpp": "carve", "video.hpp": "carve",
    "synth.hpp": "synth", "body_synth.hpp": "synth",
    "bvh.hpp": "mocap",
    "batch.hpp": "batch",
    "pipeline.hpp": "pipeline",
}
# What a file of each layer may include (io is the one checked here).
ALLOWED = {"io": {"io", "model"}}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def layer_of(root, path):
    rel = os.path.relpath(path, root).replace(os.sep, "/")
    if rel.startswith("include/kcgmm/"):
        return PUBLIC_LAYER.get(rel[len("include/kcgmm/"):], "unknown")
    if rel.startswith("src/"):
        return rel.split("/")[1]
    if rel.startswith("apps/"):
        return "apps"
    return "other"


def resolve(root, including, quote, name):
    """The project file an #include names, or None (system / third party)."""
    candidates = []
    if name.startswith("kcgmm/"):
        candidates.append(os.path.join(root, "include", name))
    if quote == '"':
        candidates.append(os.path.join(os.path.dirname(including), name))
        candidates.append(os.path.join(root, "src", name))
        candidates.append(os.path.join(root, "include", name))
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    return None


def includes(root, path, cache):
    if path not in cache:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        found = []
        for quote, name in INCLUDE.findall(text):
            target = resolve(root, path, quote, name)
            if target:
                found.append(target)
        cache[path] = found
    return cache[path]


def check(root):
    root = os.path.abspath(root)
    problems = []
    headers = os.path.join(root, "include", "kcgmm")
    for name in sorted(os.listdir(headers)):
        if name.endswith(".hpp") and name not in PUBLIC_LAYER:
            problems.append(f"include/kcgmm/{name}: not in PUBLIC_LAYER of scripts/check-layers.py (give it its layer)")
    starts = [os.path.join(headers, n) for n, layer in sorted(PUBLIC_LAYER.items()) if layer == "io"]
    io_dir = os.path.join(root, "src", "io")
    starts += [os.path.join(io_dir, n) for n in sorted(os.listdir(io_dir)) if n.endswith((".cpp", ".hpp"))]
    cache = {}
    for start in starts:
        if not os.path.isfile(start):
            continue
        own = layer_of(root, start)
        # Breadth first, remembering how each file was reached, for the message.
        came_from = {start: None}
        queue = [start]
        while queue:
            path = queue.pop(0)
            for target in includes(root, path, cache):
                if target in came_from:
                    continue
                came_from[target] = path
                layer = layer_of(root, target)
                if layer not in ALLOWED[own]:
                    chain = [target]
                    while came_from[chain[-1]]:
                        chain.append(came_from[chain[-1]])
                    rels = [os.path.relpath(p, root) for p in reversed(chain)]
                    problems.append(f"{rels[0]} ({own}) reaches {rels[-1]} ({layer}): " + " -> ".join(rels))
                    continue  # one message per upward edge; do not follow above
                queue.append(target)
    return problems


def self_test(root):
    script = os.path.abspath(__file__)
    with tempfile.TemporaryDirectory() as tmp:
        for d in ("src", "include"):
            shutil.copytree(os.path.join(root, d), os.path.join(tmp, d))
        clean = subprocess.run([sys.executable, script, tmp], capture_output=True, text=True)
        if clean.returncode != 0:
            print("self-test: the unchanged copy fails:\n" + clean.stdout, end="")
            return 1
        # Planted two steps away: a public io header includes a model header,
        # which includes a fit header.
        with open(os.path.join(tmp, "include", "kcgmm", "rotation.hpp"), "a") as f:
            f.write('\n#include "fit/statistics.hpp"  // planted by the self-test\n')
        planted = subprocess.run([sys.executable, script, tmp], capture_output=True, text=True)
        expected = "include/kcgmm/rotation.hpp -> src/fit/statistics.hpp"
        if planted.returncode == 0 or expected not in planted.stdout:
            print("self-test: the planted upward include was not caught:\n" + planted.stdout, end="")
            return 1
        print("self-test: the clean copy passes; the planted include fails with:\n  " +
              planted.stdout.splitlines()[0])
    return 0


def main(argv):
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    if argv[1:] == ["--self-test"]:
        return self_test(root)
    if len(argv) > 2:
        print(__doc__, file=sys.stderr)
        return 2
    if len(argv) == 2:
        root = argv[1]
    problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} upward include(s) from io (docs/architecture.md)")
        return 1
    print("io includes nothing above it (src/io and the public io headers, followed transitively)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
