"""docs/cli.md against the kcgmm binary: one flag vocabulary across commands.

Run by CTest as cli_vocabulary_test: /usr/bin/python3 tests/cli/vocabulary_test.py build/bin/kcgmm
(from the repository root). Checks that
  - every option two or more commands show in --help is a row of docs/cli.md's shared table that
    names exactly those commands, and every row's commands have its flag;
  - every help line of every command starts in lower case (proper names excepted);
  - every old spelling of docs/cli.md's second table is hidden from --help, still accepted, and
    prints exactly one line on stderr naming the new spelling;
  - the old spellings do what the new ones do: the same files from synth hand, synth body, carve,
    export and demo, the same table from eval.
"""
import collections
import filecmp
import json
import os
import re
import subprocess
import sys
import tempfile

K = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build/bin/kcgmm")
DOC = "docs/cli.md"
PROPER = {"EasyMocap", "OpenMP", "MakeHuman", "M-step"}  # a proper name, or the paper's term
failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def run(args, **kw):
    return subprocess.run([K] + args, capture_output=True, text=True, **kw)


def commands():
    """(path, help text) of every subcommand, depth first."""
    def walk(path):
        text = run(path + ["--help"]).stdout
        yield path, text
        if "Subcommands:" in text:
            for line in text.split("Subcommands:")[1].split("\n")[1:]:
                m = re.match(r"  (\S+)\s", line)
                if m:
                    yield from walk(path + [m.group(1)])
    return [(p, t) for p, t in walk([]) if p]


def options(text):
    """{flag: description} of a help text's Options section."""
    if "Options:" not in text:
        return {}
    body = text.split("Options:")[1].split("Subcommands:")[0]
    found, last = {}, None
    for line in body.split("\n"):
        m = re.match(r"  (-\S+)(\s.*)?$", line)  # "-q,--quiet", "--on,--no-on{false}"
        if m:
            names = re.findall(r"--[\w-]+", m.group(1))
            last = names[0]
            rest = (m.group(2) or "").strip()
            # "TEXT:{a,b}=x   description": the description after the type column, or on the
            # next line when the type column is full.
            parts = re.split(r"\s{2,}", rest, maxsplit=1)
            if len(parts) == 2:
                found[last] = parts[1]
            elif re.match(r"^(TEXT|INT|UINT|FLOAT)\b", rest) or not rest:
                found[last] = ""
            else:
                found[last] = rest
            for other in names[1:]:
                found[other] = found[last]
        elif last and line.strip() and not found[last]:
            for name in names:
                found[name] = line.strip()
    return found


def doc_tables():
    text = open(DOC).read()
    shared, old = {}, []
    section = None
    for line in text.split("\n"):
        if line.startswith("## "):
            section = line[3:].strip()
        if not line.startswith("| ") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        if section == "Shared options" and cells[0] != "concept":
            cmds = cells[2]
            for flag in re.findall(r"`(?:-\w, )?(--[\w-]+)", cells[1]):
                shared[flag] = cmds
        elif section == "Old spellings" and cells[0] != "old spelling":
            old_spelling = re.search(r"`([^`]+)`", cells[0]).group(1).split()
            new_spelling = re.search(r"`([^`]+)`", cells[2]).group(1)
            old.append((old_spelling, [c.strip() for c in cells[1].split(",")], new_spelling))
    return shared, old


cmds = commands()
names = [" ".join(p) for p, _ in cmds]
flags = collections.defaultdict(set)
for path, text in cmds:
    for flag, description in options(text).items():
        flags[flag].add(" ".join(path))
        first = re.split(r"[ /:]", description)[0] if description else ""
        if first and first[0].isupper() and first not in PROPER and not first.isupper():
            fail(f"kcgmm {' '.join(path)} {flag}: help starts in upper case: {description[:50]!r}")

shared, old = doc_tables()
for flag, where in sorted(flags.items()):
    if len(where) < 2:
        continue
    if flag not in shared:
        fail(f"{flag} is in {sorted(where)} but not in {DOC}")
        continue
    listed = set(names) if shared[flag] == "every command" else {c.strip() for c in shared[flag].split(",")}
    if listed != where:
        fail(f"{DOC}: {flag} lists {sorted(listed)}, --help has it in {sorted(where)}")
for flag, listed in shared.items():
    for c in ([] if listed == "every command" else [c.strip() for c in listed.split(",")]):
        if c not in flags[flag] if flag in flags else True:
            fail(f"{DOC}: {flag} listed for {c}, which has no such option")

# Old spellings: hidden, accepted, one line on stderr.
for spelling, where, new in old:
    for c in where:
        path = c.split()
        text = dict((" ".join(p), t) for p, t in cmds)[c]
        if spelling[0] in options(text):
            fail(f"kcgmm {c}: the old spelling {spelling[0]} shows in --help")
        r = run(path + spelling + ["--help"])
        lines = [l for l in r.stderr.split("\n") if l]
        want = f"kcgmm {c}: warning: {spelling[0]} is deprecated, use {new.split(' (')[0].split(' N')[0]}"
        if r.returncode != 0 or len(lines) != 1 or not lines[0].startswith(want.split(" use ")[0]) or \
                new.split()[0] not in lines[0]:
            fail(f"kcgmm {c} {' '.join(spelling)}: exit {r.returncode}, stderr {lines!r} (want one line: {want!r})")

# The old spellings do what the new ones do.
with tempfile.TemporaryDirectory() as t:
    def same_tree(a, b, what):
        for root, _, files in os.walk(a):
            for f in files:
                pa = os.path.join(root, f)
                pb = os.path.join(b, os.path.relpath(pa, a))
                if not os.path.exists(pb) or not filecmp.cmp(pa, pb, shallow=False):
                    fail(f"{what}: {os.path.relpath(pa, a)} differs between the old and the new spelling")
                    return

    def both(old_args, new_args, what, out_old, out_new):
        ro = run(old_args)
        rn = run(new_args)
        if ro.returncode or rn.returncode:
            fail(f"{what}: exit {ro.returncode} / {rn.returncode}: {ro.stderr[-300:]} {rn.stderr[-300:]}")
        elif "deprecated" not in ro.stderr or "deprecated" in rn.stderr:
            fail(f"{what}: the warning is missing from the old spelling or present with the new")
        return ro, rn

    both(["synth", "hand", "--out", f"{t}/h1", "--frames", "3", "--voxel", "0.008", "-q"],
         ["synth", "hand", "--out", f"{t}/h2", "--count", "3", "--voxel-size", "0.008", "-q"], "synth hand", 0, 0)
    if len(os.listdir(f"{t}/h1/frames")) != 3:
        fail("synth hand --frames 3 did not make 3 frames")
    same_tree(f"{t}/h1", f"{t}/h2", "synth hand")

    clip = "data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh"
    both(["synth", "body", "--motion", clip, "--body", "model", "--no-images", "--out", f"{t}/b1", "--cameras", "2",
          "--frames", "1", "-q"],
         ["synth", "body", "--motion", clip, "--body", "model", "--no-images", "--out", f"{t}/b2", "--camera-count",
          "2", "--count", "1", "-q"], "synth body", 0, 0)
    if sorted(os.listdir(f"{t}/b1/silhouettes")) != sorted(os.listdir(f"{t}/b2/silhouettes")) or \
            len(os.listdir(f"{t}/b1/silhouettes")) != 2:
        fail("synth body --cameras 2 did not make 2 cameras")
    same_tree(f"{t}/b1", f"{t}/b2", "synth body")

    carve = ["carve", "--cameras", f"{t}/b1/cameras.json", "--silhouettes", f"{t}/b1/silhouettes", "-q"]
    both(carve + ["--voxel", "0.05", "--out", f"{t}/c1"], carve + ["--voxel-size", "0.05", "--out", f"{t}/c2"],
         "carve", 0, 0)
    same_tree(f"{t}/c1", f"{t}/c2", "carve")

    poses = f"{t}/h1/truth.jsonl"
    for old_flag, new_flag, to in ((["--z-up"], ["--up", "z"], "trc"), (["--sigmas", "1"], ["--sigma", "1"], "gltf")):
        os.makedirs(f"{t}/e1-{to}"), os.makedirs(f"{t}/e2-{to}")
        out1, out2 = f"{t}/e1-{to}/x.{to}", f"{t}/e2-{to}/x.{to}"
        both(["export", "--poses", poses, "--to", to, "--fps", "30", "--out", out1, "-q"] + old_flag,
             ["export", "--poses", poses, "--to", to, "--fps", "30", "--out", out2, "-q"] + new_flag, "export", 0, 0)
        if not filecmp.cmp(out1, out2, shallow=False):
            fail(f"export {old_flag[0]} and {new_flag[0]} wrote different files")
    default = f"{t}/e3.trc"
    run(["export", "--poses", poses, "--to", "trc", "--fps", "30", "--out", default, "-q"])
    if open(default).read().split("\n")[6:] == open(f"{t}/e1-trc/x.trc").read().split("\n")[6:]:
        fail("export --z-up wrote the default (Y-up) markers")

    ro, rn = both(["eval", "--truth", poses, "--poses", poses, "--first", "1", "--last", "2"],
                  ["eval", "--truth", poses, "--poses", poses, "--first", "1", "--count", "2"], "eval", 0, 0)
    if ro.stdout != rn.stdout or "2 evaluated" not in ro.stdout:
        fail(f"eval --last and --count disagree: {ro.stdout[:120]!r} / {rn.stdout[:120]!r}")

    ro, rn = both(["demo", "--out", f"{t}/d1", "--frames", "3", "--report-voxels", "100", "--no-report", "-q"],
                  ["demo", "--out", f"{t}/d2", "--count", "3", "--max-voxels", "100", "--no-report", "-q"], "demo", 0, 0)
    def strip(path):  # the records without their timing and their frame file's name
        records = [json.loads(line) for line in open(path)]
        for r in records:
            r.pop("seconds", None), r.pop("source", None)
        return records
    if strip(f"{t}/d1/poses-default.jsonl") != strip(f"{t}/d2/poses-default.jsonl") or \
            len(open(f"{t}/d1/poses-default.jsonl").readlines()) != 3:
        fail("demo --frames 3 and --count 3 tracked different poses")

print(f"{len(failures)} failures; {len(cmds)} commands, {len(flags)} options, {len(old)} old spellings")
sys.exit(1 if failures else 0)
