"""The module loads, models and poses behave as the library defines them."""

import math

import numpy as np
import pytest

import kcgmm


def test_module_imports_from_the_build_tree_with_the_documented_exceptions():
    assert kcgmm.__file__.endswith(".so")
    assert issubclass(kcgmm.InputError, ValueError)
    assert issubclass(kcgmm.OptionError, ValueError)
    assert issubclass(kcgmm.MissingFileError, FileNotFoundError)
    assert issubclass(kcgmm.MissingFileError, kcgmm.InputError)
    assert issubclass(kcgmm.InputError, kcgmm.Error)


def test_hand_model_has_the_papers_16_segments_15_joints_27_dof(hand):
    assert hand.name == "hand"
    assert hand.num_segments == 16 and len(hand.segment_names) == 16
    assert hand.num_joints == 15 and len(hand.joint_names) == 15
    assert hand.num_dof == 27
    assert hand.root == "palm" and hand.segment_names[0] == "palm"
    assert "hand" in kcgmm.builtin_model_names()
    # DOF from the joint table: 6 + Σ per-joint DOF.
    assert 6 + sum(j["dof"] for j in hand.joints) == 27
    mcp = hand.joints[hand.joint_names.index("index_mcp")]
    assert mcp["type"] == "hardy_spicer" and mcp["head"] == "palm" and mcp["tail"] == "index_proximal"
    np.testing.assert_allclose(mcp["head_anchor"], [0.0257, 0.0513, -0.0033])
    assert mcp["range_deg"][0] == pytest.approx((-20, 90))


def test_second_moments_are_those_of_the_uniform_solid(hand):
    # hand.yaml: palm is an elliptic cylinder along y, length 0.0911, radii (0.0303, 0.0158):
    # r²/4 across, L²/12 along.
    palm = hand.segments[0]
    np.testing.assert_allclose(palm["second_moments"], [0.0303**2 / 4, 0.0911**2 / 12, 0.0158**2 / 4], rtol=1e-12)
    assert palm["shape"]["volume"] == pytest.approx(math.pi * 0.0303 * 0.0158 * 0.0911, rel=1e-12)


def test_rest_pose_is_the_rest_centres_moved_rigidly(hand):
    c, s = math.cos(0.3), math.sin(0.3)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    t = np.array([0.1, -0.2, 0.5])
    pose = hand.rest_pose(rotation=R, translation=t)
    assert len(pose) == 16
    np.testing.assert_allclose(pose.centers, hand.rest_centers @ R.T + t, atol=1e-15)
    np.testing.assert_allclose(pose.rotations, np.broadcast_to(R, (16, 3, 3)), atol=1e-15)
    volumes = np.array([sg["shape"]["volume"] for sg in hand.segments])
    np.testing.assert_allclose(pose.weights, volumes / volumes.sum(), rtol=1e-12)


def test_pose_arrays_are_read_only_copies(hand):
    pose = hand.rest_pose()
    centers = pose.centers
    with pytest.raises(ValueError):
        centers[0, 0] = 1.0
    assert pose.centers.dtype == np.float64 and pose.rotations.shape == (16, 3, 3)


def test_pose_from_arrays_normalises_weights_and_round_trips(hand):
    ref = hand.rest_pose()
    pose = kcgmm.Pose(ref.centers, ref.rotations, 2.0 * np.arange(1, 17))
    np.testing.assert_allclose(pose.weights, np.arange(1, 17) / np.arange(1, 17).sum())
    np.testing.assert_array_equal(pose.centers, ref.centers)
    uniform = kcgmm.Pose(ref.centers, ref.rotations)
    np.testing.assert_allclose(uniform.weights, np.full(16, 1 / 16))
    import pickle

    back = pickle.loads(pickle.dumps(pose))
    np.testing.assert_array_equal(back.centers, pose.centers)
    np.testing.assert_array_equal(back.weights, pose.weights)


def test_joint_positions_are_the_midpoints_of_both_joint_ends(hand):
    pose = kcgmm.forward_kinematics(hand, {"index_mcp": [30, 10], "thumb_cmc": [5, -20, 30]})
    points = pose.joint_positions(hand)
    assert set(hand.joint_names) | set(hand.site_names) == set(points)
    C, R = pose.centers, pose.rotations
    idx = {n: i for i, n in enumerate(hand.segment_names)}
    for j in hand.joints:
        i, m = idx[j["head"]], idx[j["tail"]]
        head_end = C[i] + R[i] @ j["head_anchor"]
        tail_end = C[m] + R[m] @ j["tail_anchor"]
        np.testing.assert_allclose(points[j["name"]], (head_end + tail_end) / 2, atol=1e-12)
        # Forward kinematics satisfies the spherical constraint exactly.
        np.testing.assert_allclose(head_end, tail_end, atol=1e-12)


def test_joint_angles_invert_forward_kinematics_in_degrees(hand):
    angles = {"index_mcp": [30.0, 10.0], "index_pip": [45.0], "thumb_cmc": [5.0, -20.0, 30.0]}
    pose = kcgmm.forward_kinematics(hand, angles, root_center=[0.1, 0.2, 0.3])
    back, root_rotation, root_center = kcgmm.joint_angles(hand, pose)
    for name, value in angles.items():
        np.testing.assert_allclose(back[name], value, atol=1e-9)
    np.testing.assert_allclose(back["ring_dip"], [0.0], atol=1e-9)
    np.testing.assert_allclose(root_center, [0.1, 0.2, 0.3], atol=1e-15)
    np.testing.assert_allclose(root_rotation, np.eye(3), atol=1e-15)
    residuals = kcgmm.joint_residuals(hand, pose)
    assert max(r["position"] for r in residuals.values()) < 1e-12
    assert max(r["axis"] for r in residuals.values()) < 1e-12


def test_point_set_stores_float32_structure_of_arrays():
    data = np.array([[1, 2, 3], [4, 5, 6]], dtype=np.float64)
    points = kcgmm.PointSet(data, voxel_size=0.01, source="mine")
    assert len(points) == 2 and points.voxel_size == 0.01 and points.source == "mine"
    np.testing.assert_array_equal(points.x, [1, 4])
    np.testing.assert_array_equal(points.z, [3, 6])
    assert points.x.dtype == np.float32 and not points.x.flags.writeable
    np.testing.assert_array_equal(points.to_numpy(), data.astype(np.float32))
