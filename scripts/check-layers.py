#!/usr/bin/python3
"""The layer check of docs/architecture.md (issue 10): io is the ground floor.

Follows every #include of src/ and include/ transitively, starting from each
file of the io layer (src/io/* and the public io headers below), and fails when
one of them reaches, directly or through any chain of project headers, a file of
a higher layer (fit, track, eval, report, export, carve, synth, mocap, batch, pipeline,
the apps). io may include io, model (the model, pose and rotation types) and the
error hierarchy; system and third-party headers are not followed. Then every
library file (tests aside) of every target (kcgmm::core, vdb, carve, synth,
report, export, pipeline, batch: TARGET_OF_FOLDER) must include only its own
target and the targets it links (TARGET_MAY_INCLUDE, as CMakeLists.txt).

    /usr/bin/python3 scripts/check-layers.py [ROOT]     # exit 1 and the chains on a violation
    /usr/bin/python3 scripts/check-layers.py --self-test
        runs the check on a temporary copy of src/ and include/, once as is
        (must pass), once with an upward include planted in a public io
        header through a second file (must fail, naming the chain) and once
        with carve including a report header (must fail).

Every public header of core must be listed in PUBLIC_LAYER (a new one fails
the check until it is given its layer); a public header outside an area's
folder (include/kcgmm/<area>/) fails it too.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

# The layer of each public header of core (include/kcgmm/core/): the folder of
# src/ that implements it. The headers of the other areas
# (include/kcgmm/<area>/) have their area as layer.
PUBLIC_LAYER = {
    "error.hpp": "io", "progress.hpp": "io", "frames.hpp": "io", "points.hpp": "io", "poses.hpp": "io", "voxel_grid.hpp": "io",
    "stream.hpp": "io",
    "model.hpp": "model", "model_file.hpp": "model", "pose.hpp": "model", "rotation.hpp": "model",
    "kinematics.hpp": "model",
    "fit.hpp": "fit", "benchmark.hpp": "fit",
    "track.hpp": "track", "quality.hpp": "track", "initialize.hpp": "track", "auto_init.hpp": "track",
    "resume.hpp": "track", "joint_convention.hpp": "track", "calibrate_widths.hpp": "track",
    "eval.hpp": "eval",
    "bvh.hpp": "mocap",
}
# The library targets (CMakeLists.txt): the folders of src/ each is built
# from, and the targets each may include (itself and those it links).
TARGET_OF_FOLDER = {
    "model": "core", "io": "core", "fit": "core", "track": "core", "eval": "core", "mocap": "core",
    "vdb": "vdb", "carve": "carve", "synth": "synth", "report": "report", "export": "export",
    "pipeline": "pipeline", "batch": "batch",
}
TARGET_MAY_INCLUDE = {
    "core": {"core"},
    "vdb": {"vdb", "core"},
    "carve": {"carve", "core"},
    "synth": {"synth", "carve", "core"},
    "report": {"report", "carve", "core"},
    "export": {"export", "core"},
    "pipeline": {"pipeline", "carve", "core"},
    "batch": {"batch", "report", "carve", "core"},
}
# What a file of each layer may include (io is the one checked here).
ALLOWED = {"io": {"io", "model"}}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def layer_of(root, path):
    rel = os.path.relpath(path, root).replace(os.sep, "/")
    if rel.startswith("include/kcgmm/core/"):
        return PUBLIC_LAYER.get(rel[len("include/kcgmm/core/"):], "unknown")
    if rel.startswith("include/kcgmm/"):
        parts = rel.split("/")
        return parts[2] if len(parts) == 4 else "unknown"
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


def target_of(root, path):
    """The library target a file belongs to, or None (tests, apps, other)."""
    rel = os.path.relpath(path, root).replace(os.sep, "/")
    parts = rel.split("/")
    if rel.startswith("include/kcgmm/") and len(parts) == 4:
        return parts[2] if parts[2] in TARGET_MAY_INCLUDE else "unknown"
    if rel.startswith("src/") and len(parts) >= 3:
        return TARGET_OF_FOLDER.get(parts[1], "unknown")
    return None


def is_test_file(path):
    name = os.path.basename(path)
    return name.endswith("_test.cpp") or name.endswith("testing.hpp") or name == "test_scratch.hpp"


def check_targets(root, cache):
    """Every library file (not tests) includes only its own target and those below it."""
    problems = []
    files = []
    for base in ("src", os.path.join("include", "kcgmm")):
        for d, _, names in os.walk(os.path.join(root, base)):
            files += [os.path.join(d, n) for n in sorted(names) if n.endswith((".cpp", ".hpp"))]
    for path in sorted(files):
        own = target_of(root, path)
        if own is None or is_test_file(path):
            continue
        if own == "unknown":
            problems.append(f"{os.path.relpath(path, root)}: in no library target (TARGET_OF_FOLDER of scripts/check-layers.py)")
            continue
        for target in includes(root, path, cache):
            other = target_of(root, target)
            if other is not None and other not in TARGET_MAY_INCLUDE[own]:
                problems.append(f"{os.path.relpath(path, root)} (kcgmm::{own}) includes {os.path.relpath(target, root)} "
                                f"(kcgmm::{other}), which kcgmm::{own} does not link")
    return problems


def check(root):
    root = os.path.abspath(root)
    problems = []
    headers = os.path.join(root, "include", "kcgmm")
    for name in sorted(os.listdir(headers)):
        if name.endswith(".hpp"):
            problems.append(f"include/kcgmm/{name}: a public header belongs in its area's folder, include/kcgmm/<area>/")
    for name in sorted(os.listdir(os.path.join(headers, "core"))):
        if name.endswith(".hpp") and name not in PUBLIC_LAYER:
            problems.append(f"include/kcgmm/core/{name}: not in PUBLIC_LAYER of scripts/check-layers.py (give it its layer)")
    starts = [os.path.join(headers, "core", n) for n, layer in sorted(PUBLIC_LAYER.items()) if layer == "io"]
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
    return problems + check_targets(root, cache)


def self_test(root):
    script = os.path.abspath(__file__)
    with tempfile.TemporaryDirectory() as tmp:
        for d in ("src", "include"):
            shutil.copytree(os.path.join(root, d), os.path.join(tmp, d))
        clean = subprocess.run([sys.executable, script, tmp], capture_output=True, text=True)
        if clean.returncode != 0:
            print("self-test: the unchanged copy fails:\n" + clean.stdout, end="")
            return 1
        print("self-test: the clean copy passes")

        def planted_fails(what, rel, line, expected):
            """`line` appended to `rel` must fail the check with `expected`; the file restored after."""
            path = os.path.join(tmp, rel)
            with open(path) as f:
                original = f.read()
            with open(path, "a") as f:
                f.write("\n" + line + "  // planted by the self-test\n")
            planted = subprocess.run([sys.executable, script, tmp], capture_output=True, text=True)
            with open(path, "w") as f:
                f.write(original)
            if planted.returncode == 0 or expected not in planted.stdout:
                print(f"self-test: the planted {what} was not caught:\n" + planted.stdout, end="")
                return False
            print(f"self-test: the planted {what} fails with:\n  " + planted.stdout.splitlines()[0])
            return True

        # Two steps away: a public io header includes a model header, which
        # includes a fit header.
        if not planted_fails("upward include", "include/kcgmm/core/rotation.hpp", '#include "fit/statistics.hpp"',
                             "include/kcgmm/core/rotation.hpp -> src/fit/statistics.hpp"):
            return 1
        # A target including one it does not link: carve reaching the report.
        if not planted_fails("include across targets", "src/carve/camera.cpp", "#include <kcgmm/report/render.hpp>",
                             "src/carve/camera.cpp (kcgmm::carve) includes include/kcgmm/report/render.hpp "
                             "(kcgmm::report)"):
            return 1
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
    print("io includes nothing above it (src/io and the public io headers, followed transitively); "
          "every library target includes only itself and the targets it links")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
