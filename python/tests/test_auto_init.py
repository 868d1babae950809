"""auto_initialize, calibrate_widths and width_defaults: the start `kcgmm track` makes without
--init (docs/auto-init.md), from Python, record for record the command line's."""
import json
import os
import re
import subprocess

import numpy as np
import pytest

import kcgmm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLE = os.path.join(ROOT, "data", "capture-sample")
# The build's command line, beside the module's folder (build/python -> build/bin).
CLI = os.path.normpath(os.path.join(os.path.dirname(kcgmm.__file__), "..", "bin", "kcgmm"))


@pytest.fixture(scope="module")
def capture(tmp_path_factory):
    """The shared capture sample carved at 2 cm, as scripts/body-accuracy.sh does."""
    assert os.access(CLI, os.X_OK), f"needs the build's command line {CLI}"
    d = tmp_path_factory.mktemp("capture")
    subprocess.run([CLI, "carve", "--cameras", os.path.join(SAMPLE, "cameras.json"), "--silhouettes",
                    os.path.join(SAMPLE, "silhouettes"), "--voxel-size", "0.02", "--out", str(d / "frames"),
                    "--quiet"], check=True, stdout=subprocess.DEVNULL)
    return d


def records(path):
    with open(path) as f:
        return [json.loads(line) for line in f]


def test_width_defaults_are_the_command_lines():
    assert kcgmm.width_defaults(kcgmm.load_model("body")) == {"outlier_weight": 0.02, "parameter_tolerance": 0.05}
    assert kcgmm.width_defaults(kcgmm.load_model("hand")) == {}


def test_the_command_lines_start_from_python_gives_its_poses(capture, capsys):
    """docs/python.md's second example, run on the capture sample: the records of `kcgmm track`."""
    text = open(os.path.join(ROOT, "docs", "python.md")).read()
    block = re.findall(r"```python\n(.*?)```", text, flags=re.S)[1]
    assert "auto_initialize" in block
    frames = str(capture / "frames")
    python_out = capture / "python.jsonl"
    code = block.replace('"cs/frames"', repr(frames)).replace('"cs/poses.jsonl"', repr(str(python_out)))
    scope = {}
    exec(compile(code, "docs/python.md", "exec"), scope)
    assert "40 frames," in capsys.readouterr().out
    found, widths, body = scope["found"], scope["widths"], scope["body"]
    assert found["frame"] == 0 and found["skipped_empty"] == 0
    assert 0.85 < found["scale"] < 1.0  # the capsule body is 1.50 m tall, the model 1.67 m
    assert found["candidates_tracked"] >= 2 and found["motion_frames"] == 10
    assert found["chosen"]["name"] in found["text"]
    assert scope["model"].segment_names == body.segment_names
    assert widths["frames"] == 5
    assert set(widths["scale"]) == {"torso", "left_thigh", "left_shin", "right_thigh", "right_shin"}
    assert all(1.0 <= f <= 1.6 for scale in widths["scale"].values() for f in scale)
    results = scope["results"]
    assert all(isinstance(r["lost"], bool) and "explained" in r["quality"] for _, r in results)

    cli_out = capture / "cli.jsonl"
    subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--out", str(cli_out), "--quiet"],
                   check=True, stderr=subprocess.DEVNULL)
    ours, theirs = records(python_out), records(cli_out)
    assert len(ours) == len(theirs) == 40
    for a, b, (_, report) in zip(ours, theirs, results):
        assert a["frame"] == b["frame"]
        assert a["joints"].keys() == b["joints"].keys()
        worst = max(np.abs(np.subtract(a["joints"][n], b["joints"][n])).max() for n in a["joints"])
        assert worst < 1e-6, (a["frame"], worst)
        assert report["lost"] == b["quality"]["lost"]
    truth = records(os.path.join(SAMPLE, "truth.jsonl"))
    assert kcgmm.evaluate(truth, ours)["joint_error"]["mean"] < 0.06  # issue 11: < 6 cm without --init


def test_track_with_the_silhouettes_gives_the_command_lines_poses(capture):
    """cameras= and silhouettes=: the limb search's silhouette check of `kcgmm track --cameras
    --silhouettes`, record for record; one without the other is refused."""
    frames = str(capture / "frames")
    cameras, masks = os.path.join(SAMPLE, "cameras.json"), os.path.join(SAMPLE, "silhouettes")
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    model, start, _ = kcgmm.auto_initialize(body, frames, **options)
    model, start, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    python_out = capture / "python-silhouettes.jsonl"
    results = kcgmm.track(model, frames, start, out=python_out, cameras=cameras, silhouettes=masks, **options)
    cli_out = capture / "cli-silhouettes.jsonl"
    subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--out", str(cli_out), "--cameras", cameras,
                    "--silhouettes", masks, "--quiet"], check=True, stderr=subprocess.DEVNULL)
    ours, theirs = records(python_out), records(cli_out)
    assert len(ours) == len(theirs) == len(results) == 40
    for a, b in zip(ours, theirs):
        assert a["frame"] == b["frame"] and a.get("recovery") == b.get("recovery")
        worst = max(np.abs(np.subtract(a["joints"][n], b["joints"][n])).max() for n in a["joints"])
        assert worst < 1e-6, (a["frame"], worst)
    with pytest.raises(kcgmm.OptionError, match="go together"):
        kcgmm.track(model, frames, start, cameras=cameras)
    with pytest.raises(kcgmm.InputError, match="no_such_folder"):
        kcgmm.track(model, frames, start, cameras=cameras, silhouettes=os.path.join(SAMPLE, "no_such_folder"))


def test_a_given_height_sets_the_lengths_as_the_command_line_does(capture):
    """subject_height= (`kcgmm track --subject-height`): the lengths scaled to the given standing
    height, not searched; record for record the command line's."""
    frames = str(capture / "frames")
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    model, start, found = kcgmm.auto_initialize(body, frames, subject_height=1.5, **options)
    assert found["subject_height"] == 1.5
    assert found["scale"] == pytest.approx(1.5 / found["model_height"], rel=1e-12)
    assert "(the subject's height given, 1.50 m)" in found["text"]
    assert found["warnings"] == []
    model, first, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    python_out = capture / "height-python.jsonl"
    kcgmm.track(model, frames, first, out=python_out, **options)
    cli_out = capture / "height-cli.jsonl"
    subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--subject-height", "1.5", "--out",
                    str(cli_out), "--quiet"], check=True, stderr=subprocess.DEVNULL)
    ours, theirs = records(python_out), records(cli_out)
    assert len(ours) == len(theirs) == 40
    for a, b in zip(ours, theirs):
        worst = max(np.abs(np.subtract(a["joints"][n], b["joints"][n])).max() for n in a["joints"])
        assert worst < 1e-6, (a["frame"], worst)
    with pytest.raises(kcgmm.OptionError, match=r"0.9-2.5 m \(got 3\)"):
        kcgmm.auto_initialize(body, frames, subject_height=3)
    with pytest.raises(kcgmm.OptionError, match="needs scale=True"):
        kcgmm.auto_initialize(body, frames, subject_height=1.5, scale=False)


def test_bad_starts_are_refused_with_what_was_found(tmp_path):
    hand = kcgmm.load_model("hand")
    box = np.stack(np.meshgrid(*[np.arange(0, 0.3, 0.02)] * 3), -1).reshape(-1, 3)
    with pytest.raises(kcgmm.OptionError, match="needs a human body model"):
        kcgmm.auto_initialize(hand, [box])
    with pytest.raises(kcgmm.InputError, match="hull far too small for a body"):
        kcgmm.auto_initialize(kcgmm.load_model("body"), [box])
    body = kcgmm.load_model("body")
    with pytest.raises(kcgmm.OptionError, match="no_such_segment"):
        kcgmm.calibrate_widths(body, [box], body.rest_pose(), ["no_such_segment"])


def test_the_command_lines_start_from_an_init_of_joints_gives_its_poses(capture):
    """start_from_joints, calibrate_widths and track(joints=): the records of `kcgmm track --init
    init_joints.json` (lengths scaled to the joints, widths from the hull, the init's convention)."""
    frames = str(capture / "frames")
    init = os.path.join(SAMPLE, "init_joints.json")
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    model, start, given = kcgmm.start_from_joints(body, init)
    assert given["exchanged"] == []
    assert given["scale"]["torso"] < 0.85  # the capsule body's torso is shorter than the model's
    assert any(line.startswith("segment lengths calibrated to the init joints: torso 0.7") for line in given["text"])
    assert set(given["joints"]) == set(json.load(open(init))["joints"])
    model, first, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    python_out = capture / "joints-python.jsonl"
    results = kcgmm.track(model, frames, first, out=python_out, joints=given["joints"], joints_pose=start, **options)
    cli_out = capture / "joints-cli.jsonl"
    subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--init", init, "--out", str(cli_out),
                    "--quiet"], check=True, stderr=subprocess.DEVNULL)
    ours, theirs = records(python_out), records(cli_out)
    assert len(ours) == len(theirs) == 40
    for a, b, (_, report) in zip(ours, theirs, results):
        assert a["joints"].keys() == b["joints"].keys() == report["joints"].keys()
        worst = max(np.abs(np.subtract(a["joints"][n], b["joints"][n])).max() for n in a["joints"])
        assert worst < 1e-6, (a["frame"], worst)
        assert max(np.abs(np.subtract(a["joints"][n], report["joints"][n])).max() for n in a["joints"]) < 1e-9
    truth = records(os.path.join(SAMPLE, "truth.jsonl"))
    assert kcgmm.evaluate(truth, ours)["joint_error"]["mean"] < 0.04  # issue 11: < 4 cm with the joint init
    # Without the convention the head is the model's (the top of the skull), several cm off.
    plain = kcgmm.track(model, frames, first, **options)
    head = [np.linalg.norm(np.subtract(r["joints"]["head"], t["joints"]["head"])) for (_, r), t in zip(plain, truth)]
    assert np.mean(head) > 0.08


def test_an_init_with_its_arms_labelled_the_other_way_round_is_renamed():
    body = kcgmm.load_model("body")
    record = json.load(open(os.path.join(SAMPLE, "init_joints.json")))
    joints = record["joints"]
    swapped = {}
    for name, p in joints.items():
        arm = any(part in name for part in ("shoulder", "elbow", "wrist"))
        other = name.replace("left_", "right_") if name.startswith("left_") else name.replace("right_", "left_")
        swapped[other if arm else name] = p
    _, pose, report = kcgmm.start_from_joints(body, {"frame": 0, "joints": swapped})
    assert [e["pair"] for e in report["exchanged"]] == ["shoulder"]
    assert report["exchanged"][0]["rms_exchanged"] < report["exchanged"][0]["rms_given"] - 0.02
    assert "limbs below left_shoulder and right_shoulder are exchanged" in report["text"][0]
    for name in joints:
        assert np.allclose(report["joints"][name], joints[name])
    _, _, kept = kcgmm.start_from_joints(body, {"frame": 0, "joints": swapped}, check_sides=False)
    assert kept["exchanged"] == []
    assert np.allclose(kept["joints"]["left_elbow"], joints["right_elbow"])


def test_a_warning_that_comes_back_is_logged_once_then_counted(capture, caplog):
    """As on the command line: each kind of per-frame warning at WARNING once, its repeats at
    DEBUG, and one WARNING line per kind repeated at the end, matching the reports."""
    import collections
    import logging
    frames = str(capture / "frames")
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    model, start, _ = kcgmm.start_from_joints(body, os.path.join(SAMPLE, "init_joints.json"))
    model, first, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    with caplog.at_level(logging.DEBUG, logger="kcgmm"):
        results = kcgmm.track(model, frames, first, **options)
    in_reports = collections.Counter(re.sub(r"\(.*\)", "(#)", w) for _, r in results for w in r["warnings"]
                                     if w.startswith("segment"))
    assert in_reports, "the capture sample has no segment warning to test with"
    warned = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    for kind, n in in_reports.items():
        assert sum(kind.split(" (")[0] in m and "repeated" not in m for m in warned) == 1, kind
        if n > 1:
            assert f"repeated {n - 1} times: {kind}" in warned, (kind, warned)


def test_the_convention_on_several_frames_of_joints_is_the_command_lines(capture, tmp_path):
    """track(joints=, later_joints=): the records of `kcgmm track --init FILE --convention-frames 10`,
    FILE the sample's joints of frames 0-9, and nearer the sample's joints than the first frame's alone."""
    frames = str(capture / "frames")
    truth = records(os.path.join(SAMPLE, "truth.jsonl"))
    init = tmp_path / "init10.jsonl"
    init.write_text("".join(json.dumps({"frame": r["frame"], "joints": r["joints"]}) + "\n" for r in truth[:10]))
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    model, start, given = kcgmm.start_from_joints(body, init)
    model, first, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    later = {r["frame"] - truth[0]["frame"]: r["joints"] for r in truth[1:10]}
    ten = kcgmm.track(model, frames, first, joints=given["joints"], joints_pose=start, later_joints=later, **options)
    one = kcgmm.track(model, frames, first, joints=given["joints"], joints_pose=start, **options)
    cli_out = tmp_path / "cli.jsonl"
    subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--init", str(init), "--convention-frames",
                    "10", "--out", str(cli_out), "--quiet"], check=True, stderr=subprocess.DEVNULL)
    theirs = records(cli_out)
    assert len(theirs) == len(ten) == 40
    for (_, report), b in zip(ten, theirs):
        worst = max(np.abs(np.subtract(report["joints"][n], b["joints"][n])).max() for n in b["joints"])
        assert worst < 1e-6, (b["frame"], worst)
    as_records = lambda results: [{"frame": r["frame"], "joints": r["joints"]} for _, r in results]
    mean_ten = kcgmm.evaluate(truth, as_records(ten))["joint_error"]["mean"]
    mean_one = kcgmm.evaluate(truth, as_records(one))["joint_error"]["mean"]
    assert mean_ten < mean_one, (mean_ten, mean_one)
    with pytest.raises(kcgmm.OptionError, match="later_joints= are more frames of the joints= init"):
        kcgmm.track(model, frames, first, later_joints=later, **options)


def test_the_convention_sides_are_the_command_lines(capture, tmp_path):
    """track(joints=, convention_sides=): 'pooled' (the default) and 'own' give the records of `kcgmm track
    --init FILE --convention-sides pooled|own`; pooled, each left joint's offset from the init is the right's
    mirrored, so the two differ."""
    frames = str(capture / "frames")
    body = kcgmm.load_model("body")
    options = kcgmm.width_defaults(body)
    init = os.path.join(SAMPLE, "init_joints.json")
    model, start, given = kcgmm.start_from_joints(body, init)
    model, first, _ = kcgmm.calibrate_widths(model, frames, start, **options)
    ours = {sides: kcgmm.track(model, frames, first, joints=given["joints"], joints_pose=start,
                               convention_sides=sides, **options) for sides in ("pooled", "own")}
    for sides, results in ours.items():
        cli_out = tmp_path / f"{sides}.jsonl"
        subprocess.run([CLI, "track", "--model", "body", "--frames", frames, "--init", init, "--convention-sides",
                        sides, "--out", str(cli_out), "--quiet"], check=True, stderr=subprocess.DEVNULL)
        theirs = records(cli_out)
        assert len(theirs) == len(results) == 40
        for (_, report), b in zip(results, theirs):
            worst = max(np.abs(np.subtract(report["joints"][n], b["joints"][n])).max() for n in b["joints"])
            assert worst < 1e-6, (sides, b["frame"], worst)
    apart = max(np.abs(np.subtract(a["joints"]["left_knee"], b["joints"]["left_knee"])).max()
                for (_, a), (_, b) in zip(ours["pooled"], ours["own"]))
    assert apart > 1e-3, apart
    with pytest.raises(kcgmm.OptionError, match="convention_sides= is 'pooled' or 'own'"):
        kcgmm.track(model, frames, first, joints=given["joints"], convention_sides="mirrored", **options)
