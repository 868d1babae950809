"""Pose records and files: round trips through the library's JSON-lines format; evaluation."""

import json

import numpy as np
import pytest

import kcgmm
from kcgmm_testing import random_rotations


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
