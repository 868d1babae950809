"""track(): warm-started EM over a sequence, streamed to a poses file."""

import logging

import numpy as np

import kcgmm
from kcgmm_testing import sample_pose


def sequence(hand, frames, rng):
    truths, clouds = [], []
    for k in range(frames):
        angles = {"index_mcp": [10.0 + 5 * k, 0.0], "middle_pip": [20.0 + 5 * k], "thumb_mcp": [5.0 * k]}
        truth = kcgmm.forward_kinematics(hand, angles, root_center=[0.002 * k, 0.0, 0.3])
        truths.append(truth)
        clouds.append(sample_pose(hand, truth, 3000, rng)[0])
    return truths, clouds


def test_track_follows_a_moving_hand_and_streams_one_line_per_frame(hand, rng, tmp_path, caplog):
    truths, clouds = sequence(hand, 4, rng)
    out = tmp_path / "track.jsonl"
    seen = []
    start = kcgmm.forward_kinematics(hand, {"index_mcp": [0.0, 0.0]}, root_center=[0.0, 0.0, 0.3])
    with caplog.at_level(logging.DEBUG, logger="kcgmm"):
        results = kcgmm.track(hand, clouds, start, out=out, on_frame=lambda p, r: seen.append(r["frame"]))
    assert seen == [0, 1, 2, 3] and len(results) == 4
    assert sum("frames[2]" in m for m in caplog.messages) >= 1
    records = kcgmm.read_poses(out)
    assert [r["frame"] for r in records] == [0, 1, 2, 3]
    assert all(r["points"] == len(c) for r, c in zip(records, clouds))
    assert all(r["iterations"] == res[1]["iterations"] for r, res in zip(records, results))
    for (pose, report), truth, cloud in zip(results, truths, clouds):
        assert report["points"] == len(cloud) and report["name"] == f"frames[{report['frame']}]"
        errors = [np.linalg.norm(pose.joint_positions(hand)[n] - truth.joint_positions(hand)[n]) for n in hand.joint_names]
        assert np.mean(errors) < 0.002
    truth_records = [kcgmm.make_record(hand, t, frame=k) for k, t in enumerate(truths)]
    assert kcgmm.evaluate(truth_records, out)["joint_error"]["mean"] < 0.002
    # The results list itself evaluates the same as the file.
    same = kcgmm.evaluate(truth_records, results, model=hand)
    assert same["joint_error"]["mean"] == kcgmm.evaluate(truth_records, out)["joint_error"]["mean"]


def test_track_carries_the_pose_over_an_empty_frame_and_respects_first_and_max(hand, rng):
    truths, clouds = sequence(hand, 2, rng)
    frames = [clouds[0], np.zeros((0, 3), dtype=np.float32), clouds[1]]
    results = kcgmm.track(hand, frames, truths[0], first_frame=0, max_frames=2)
    assert len(results) == 2
    assert results[1][1]["empty"] and results[1][1]["points"] == 0
    np.testing.assert_array_equal(results[1][0].centers, results[0][0].centers)
    tail = kcgmm.track(hand, frames, truths[0], first_frame=2)
    assert [r["frame"] for _, r in tail] == [2]


def test_track_raises_after_handing_out_the_frames_before_a_bad_one(hand, rng):
    _, clouds = sequence(hand, 1, rng)
    bad = np.zeros((5, 3))
    bad[2, 0] = np.nan
    seen = []
    try:
        kcgmm.track(hand, [clouds[0], bad], hand.rest_pose(), on_frame=lambda p, r: seen.append(r["frame"]))
    except ValueError as e:
        assert "frames[1]" in str(e) and "point 2 is not finite" in str(e)
    else:
        raise AssertionError("a NaN frame must raise")
    assert seen == [0]


def test_exception_in_the_callback_stops_tracking_and_propagates(hand, rng):
    _, clouds = sequence(hand, 2, rng)

    def stop(pose, report):
        raise KeyError("stop here")

    try:
        kcgmm.track(hand, clouds, hand.rest_pose(), on_frame=stop)
    except KeyError as e:
        assert "stop here" in str(e)
    else:
        raise AssertionError("the callback's exception must propagate")
