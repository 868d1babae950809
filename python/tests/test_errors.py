"""Bad input raises a Python exception that says what is wrong (never a crash or NaN)."""

import numpy as np
import pytest

import kcgmm


def test_nan_point_raises_value_error_naming_the_point(hand):
    points = np.zeros((10, 3), dtype=np.float32)
    points[5, 1] = np.nan
    for call in (kcgmm.fit, kcgmm.e_step, kcgmm.log_likelihood):
        with pytest.raises(ValueError, match="point 5 is not finite") as info:
            call(hand, points, hand.rest_pose())
        assert isinstance(info.value, kcgmm.InputError)
        assert info.value.reason.startswith("point 5")
    with pytest.raises(ValueError, match="not finite"):
        kcgmm.PointSet(np.array([[np.inf, 0, 0]]))


def test_points_of_the_wrong_shape_raise_value_error(hand):
    for bad in (np.zeros((10, 2)), np.zeros(9), np.zeros((3, 3, 3)), np.zeros((0,))):
        with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
            kcgmm.fit(hand, bad, hand.rest_pose())


def test_points_that_are_not_numbers_raise_type_error(hand):
    with pytest.raises(TypeError):
        kcgmm.fit(hand, np.array([["a", "b", "c"]]), hand.rest_pose())
    with pytest.raises(TypeError):
        kcgmm.fit(hand, object(), hand.rest_pose())


def test_missing_model_file_raises_file_not_found_naming_it(tmp_path):
    path = tmp_path / "no_such_model.yaml"
    with pytest.raises(FileNotFoundError, match="no_such_model.yaml") as info:
        kcgmm.load_model(path)
    assert isinstance(info.value, ValueError) and info.value.filename == str(path)
    with pytest.raises(kcgmm.MissingFileError, match="neither a built-in model"):
        kcgmm.load_model("no_such_builtin")


def test_malformed_model_file_names_file_and_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("kcgmm_model: 1\nname: x\nsegments: [\n")
    with pytest.raises(kcgmm.InputError) as info:
        kcgmm.load_model(path)
    assert info.value.file == str(path) and str(path) in str(info.value)


def test_pose_of_another_model_size_is_refused(hand):
    other = kcgmm.Pose(np.zeros((3, 3)), np.broadcast_to(np.eye(3), (3, 3, 3)))
    with pytest.raises(ValueError, match="3 components"):
        kcgmm.fit(hand, np.zeros((4, 3)), other)
    with pytest.raises(ValueError, match="3 components"):
        other.joint_positions(hand)


def test_invalid_options_raise_option_error(hand):
    pts, pose = np.zeros((4, 3)), hand.rest_pose()
    with pytest.raises(kcgmm.OptionError, match="unknown M-step 'fast'"):
        kcgmm.fit(hand, pts, pose, m_step="fast")
    with pytest.raises(kcgmm.OptionError, match="max_iterations"):
        kcgmm.fit(hand, pts, pose, max_iterations=0)
    with pytest.raises(kcgmm.OptionError, match="tolerance"):
        kcgmm.fit(hand, pts, pose, tolerance=float("nan"))
    with pytest.raises(kcgmm.OptionError, match="constraint_weight"):
        kcgmm.fit(hand, pts, pose, constraint_weight=-1)


def test_pose_arrays_are_validated():
    eye = np.broadcast_to(np.eye(3), (2, 3, 3))
    with pytest.raises(ValueError, match=r"rotations must have shape \(2, 3, 3\)"):
        kcgmm.Pose(np.zeros((2, 3)), np.eye(3))
    with pytest.raises(ValueError, match=r"rotations\[1\] is not a rotation"):
        kcgmm.Pose(np.zeros((2, 3)), np.stack([np.eye(3), 2 * np.eye(3)]))
    with pytest.raises(ValueError, match=r"centers\[0\] is not finite"):
        kcgmm.Pose(np.array([[np.nan, 0, 0], [0, 0, 0]]), eye)
    with pytest.raises(ValueError, match="weights sum to zero"):
        kcgmm.Pose(np.zeros((2, 3)), eye, [0, 0])
    with pytest.raises(ValueError, match=r"weights\[1\]"):
        kcgmm.Pose(np.zeros((2, 3)), eye, [1, -1])


def test_bad_pose_record_names_the_field(hand):
    record = kcgmm.make_record(hand, hand.rest_pose())
    record["segments"]["palm"]["rotation"] = [1, 0, 0]
    with pytest.raises(kcgmm.InputError, match="segments.palm.rotation must be 9 numbers"):
        kcgmm.pose_from_record(hand, record)
    del record["frame"]
    with pytest.raises(kcgmm.InputError, match='missing "frame"'):
        kcgmm.write_poses("/tmp/never-written.jsonl", [record])


def test_unknown_joint_or_wrong_angle_count_in_forward_kinematics(hand):
    with pytest.raises(ValueError, match="no joint 'wrist'"):
        kcgmm.forward_kinematics(hand, {"wrist": [1, 2, 3]})
    with pytest.raises(ValueError, match="revolute joint has 1 angle"):
        kcgmm.forward_kinematics(hand, {"index_pip": [1, 2]})


def test_missing_pose_and_frame_files_raise_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.jsonl: no such file"):
        kcgmm.read_poses(tmp_path / "nothing.jsonl")
    with pytest.raises(FileNotFoundError):
        kcgmm.read_pose(tmp_path / "nothing.json")
    with pytest.raises(kcgmm.InputError):
        kcgmm.read_frame(tmp_path / "nothing.binvox")
