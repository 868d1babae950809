"""Pose records and files: round trips through the library's JSON-lines format; evaluation."""

import json
import os
import subprocess

import numpy as np
import pytest

import kcgmm
from kcgmm_testing import random_rotations

KCGMM_CLI = os.path.normpath(os.path.join(os.path.dirname(kcgmm.__file__), "..", "bin", "kcgmm"))


def random_pose(model, rng):
    return kcgmm.Pose(model.rest_centers + rng.normal(scale=0.01, size=(model.num_segments, 3)),
                      random_rotations(model.num_segments, rng), rng.uniform(0.1, 1.0, model.num_segments))


def test_write_then_read_poses_round_trips_every_number(hand, rng, tmp_path):
    poses = [random_pose(hand, rng) for _ in range(3)]
    path = tmp_path / "poses.jsonl"
    kcgmm.write_poses(path, poses, model=hand)
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(l)["schema"] == kcgmm.POSE_SCHEMA for l in lines)
    records = kcgmm.read_poses(path)
    assert [r["frame"] for r in records] == [0, 1, 2]
    for pose, record in zip(poses, records):
        back = kcgmm.pose_from_record(hand, record)
        np.testing.assert_array_equal(back.centers, pose.centers)
        np.testing.assert_allclose(back.rotations, pose.rotations, atol=1e-15)
        np.testing.assert_allclose(back.weights, pose.weights, rtol=1e-15)
        for name, p in pose.joint_positions(hand).items():
            assert record["joints"][name] == list(p)
    # Dicts written back give the same file.
    again = tmp_path / "again.jsonl"
    kcgmm.write_poses(again, records)
    assert again.read_text() == path.read_text()


def test_record_accepts_numpy_values_and_read_pose_loads_the_named_model(hand, tmp_path):
    pose = kcgmm.forward_kinematics(hand, {"index_pip": [50.0]})
    record = kcgmm.make_record(hand, pose, frame=7)
    assert record["model"] == "hand" and record["frame"] == 7
    record["segments"]["palm"]["center"] = np.array(record["segments"]["palm"]["center"])
    record["frame"] = np.int64(7)
    path = tmp_path / "init.json"
    kcgmm.write_poses(path, [record])
    back = kcgmm.read_pose(path)  # model "hand" from the record
    np.testing.assert_allclose(back.centers, pose.centers, atol=1e-15)


def test_evaluate_a_pose_file_against_itself_is_zero_and_a_shift_is_its_length(hand, rng, tmp_path):
    poses = [random_pose(hand, rng) for _ in range(4)]
    path = tmp_path / "truth.jsonl"
    kcgmm.write_poses(path, poses, model=hand)
    same = kcgmm.evaluate(path, path)
    assert same["joint_error"]["max"] == 0.0 and same["frames"]["evaluated"] == 4
    shift = np.array([0.003, -0.004, 0.0])  # 5 mm
    shifted = [kcgmm.Pose(p.centers + shift, p.rotations, p.weights) for p in poses]
    report = kcgmm.evaluate(path, shifted, model=hand, relative_to="index_mcp")
    assert report["joint_error"]["mean"] == pytest.approx(0.005, rel=1e-9)
    assert report["center_error"]["max"] == pytest.approx(0.005, rel=1e-9)
    assert report["angle_error_deg"]["max"] == pytest.approx(0.0, abs=1e-6)
    assert report["relative_joint_error"]["max"] == pytest.approx(0.0, abs=1e-9)
    assert set(report["per_joint"]) >= set(hand.joint_names)


def test_evaluate_matches_frames_by_number_not_position(hand, rng):
    poses = [random_pose(hand, rng) for _ in range(3)]
    truth = [kcgmm.make_record(hand, p, frame=f) for f, p in zip((10, 11, 12), poses)]
    estimate = list(reversed(truth))[:2]  # frames 12, 11
    report = kcgmm.evaluate(truth, estimate)
    assert report["frames"]["evaluated_list"] == [11, 12]
    assert report["frames"]["truth_only_list"] == [10]
    assert report["joint_error"]["max"] == 0.0


def test_export_poses_lowpassed_equals_the_cli_and_falls_back_to_the_fit_without_lowpass(tmp_path, rng):
    body = kcgmm.load_model("body")
    rest = body.rest_pose()
    records = []
    for f in range(30):
        pose = kcgmm.Pose(rest.centers + rng.normal(0, 0.01, rest.centers.shape) + [0.04 * f, 0, 0],
                          rest.rotations, rest.weights)
        records.append(kcgmm.make_record(body, pose, frame=f))
    path = tmp_path / "poses.jsonl"
    kcgmm.write_poses(path, records)
    out = tmp_path / "low.jsonl"
    report = kcgmm.export_poses(path, "poses", out, fps=30, lowpass=6)
    assert report == {"out": str(out), "format": "poses", "model": "body", "frames": 30, "frame_rate": 30.0,
                      "gaps": 0}
    low = kcgmm.read_poses(out)
    assert all(r["filter"] == "zero-lag Butterworth low-pass, 6 Hz, order 4" for r in low)
    cli = tmp_path / "cli.jsonl"
    subprocess.run([KCGMM_CLI, "export", "--poses", str(path), "--to", "poses", "--fps", "30", "--lowpass", "6",
                    "--out", str(cli), "-q"], check=True)
    assert low == kcgmm.read_poses(cli)
    # The noise on the centres falls: the filtered centres are nearer the straight walk.
    straight = np.array([rest.centers + [0.04 * f, 0, 0] for f in range(30)])
    raw = np.array([[r["segments"][s]["center"] for s in body.segment_names] for r in records])
    got = np.array([[r["segments"][s]["center"] for s in body.segment_names] for r in low])
    assert np.abs(got - straight).mean() < 0.75 * np.abs(raw - straight).mean()
    # model= takes a Model object; without lowpass the poses come back as fitted.
    plain = kcgmm.export_poses(path, "poses", tmp_path / "plain.jsonl", model=body, fps=30)
    assert plain["frames"] == 30
    assert [r["joints"] for r in kcgmm.read_poses(tmp_path / "plain.jsonl")] == [r["joints"] for r in records]
    with pytest.raises(kcgmm.OptionError, match="lowpass"):
        kcgmm.export_poses(path, "bvh", tmp_path / "a.bvh", lowpass=6)
    with pytest.raises(kcgmm.InputError, match="--fps"):
        kcgmm.export_poses(path, "trc", tmp_path / "a.trc")
