"""fit(), e_step(), log_likelihood() on points sampled inside a posed hand."""

import numpy as np
import pytest

import kcgmm
from kcgmm_testing import sample_pose

TRUE_ANGLES = {
    "thumb_cmc": [10.0, -25.0, 20.0],
    "thumb_mcp": [20.0],
    "index_mcp": [35.0, 5.0],
    "index_pip": [40.0],
    "middle_mcp": [20.0, 0.0],
    "middle_pip": [30.0],
    "ring_mcp": [15.0, -5.0],
    "little_mcp": [25.0, -8.0],
    "little_pip": [35.0],
}
ROOT_CENTER = np.array([0.05, -0.02, 0.4])


def tilted(angle_deg):
    a = np.radians(angle_deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


@pytest.fixture(scope="module")
def scene():
    hand = kcgmm.load_model("hand")
    rng = np.random.default_rng(7)
    truth = kcgmm.forward_kinematics(hand, TRUE_ANGLES, root_rotation=tilted(20), root_center=ROOT_CENTER)
    points, _ = sample_pose(hand, truth, 6000, rng)
    # Start: every angle 12 degrees off, the root 4 mm and 5 degrees away.
    start_angles = {name: [a + 12.0 for a in v] for name, v in TRUE_ANGLES.items()}
    start = kcgmm.forward_kinematics(hand, start_angles, root_rotation=tilted(25),
                                     root_center=ROOT_CENTER + [0.004, 0.0, -0.002])
    return hand, truth, points, start


def joint_errors(model, a, b):
    pa, pb = a.joint_positions(model), b.joint_positions(model)
    return np.array([np.linalg.norm(pa[n] - pb[n]) for n in model.joint_names])


def test_fit_recovers_the_pose_the_points_were_sampled_from(scene):
    hand, truth, points, start = scene
    before = joint_errors(hand, start, truth)
    pose, report = kcgmm.fit(hand, points, start)
    after = joint_errors(hand, pose, truth)
    assert before.mean() > 0.008  # the start is far off ...
    assert after.mean() < 0.002 and after.max() < 0.004  # ... the fit lands within a few mm
    assert report["converged"] and 1 <= report["iterations"] <= 100
    history = report["objective_history"]
    assert len(history) == report["iterations"] + 1
    assert report["objective"] == pytest.approx(history[-1])
    assert report["objective"] == pytest.approx(report["log_likelihood"] + report["log_prior"])
    assert history[-1] > history[0]
    assert set(report["residuals"]) == set(hand.joint_names)
    assert max(r["position"] for r in report["residuals"].values()) < 0.002
    # The start pose is not modified.
    np.testing.assert_array_equal(start.centers, scene[3].centers)


def test_paper_m_step_also_improves_the_objective(scene):
    hand, truth, points, start = scene
    pose, report = kcgmm.fit(hand, points, start, m_step="paper", max_iterations=30)
    assert report["objective"] > report["objective_history"][0]
    assert joint_errors(hand, pose, truth).mean() < joint_errors(hand, start, truth).mean()


def test_fit_accepts_a_point_set_and_float64_arrays_with_identical_results(scene):
    hand, _, points, start = scene
    a, ra = kcgmm.fit(hand, points, start, max_iterations=5)
    b, rb = kcgmm.fit(hand, kcgmm.PointSet(points), start, max_iterations=5)
    c, rc = kcgmm.fit(hand, points.astype(np.float64), start, max_iterations=5)
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(a.centers, c.centers)
    assert ra["objective"] == rb["objective"] == rc["objective"]


def test_fit_results_do_not_depend_on_the_thread_count(scene):
    hand, _, points, start = scene
    one, r1 = kcgmm.fit(hand, points, start, threads=1, max_iterations=10)
    two, r2 = kcgmm.fit(hand, points, start, threads=2, max_iterations=10)
    np.testing.assert_array_equal(one.centers, two.centers)
    assert r1["objective"] == r2["objective"]


def test_objective_is_log_likelihood_plus_log_prior(scene):
    hand, _, points, start = scene
    terms = kcgmm.objective(hand, points, start)
    assert terms["log_likelihood"] == kcgmm.log_likelihood(hand, points, start)
    assert terms["objective"] == pytest.approx(terms["log_likelihood"] + terms["log_prior"], rel=1e-15)
    # A pose from forward kinematics meets every constraint: its prior is the constant
    # normalisation, the same at any such pose.
    rest = kcgmm.objective(hand, points, hand.rest_pose())
    assert rest["log_prior"] == pytest.approx(terms["log_prior"], rel=1e-9)
    assert kcgmm.objective(hand, points, start, constraint_weight=0.0)["log_prior"] == 0.0


def test_e_step_responsibilities_sum_to_one_and_favour_the_sampled_segment(scene):
    hand, truth, points, _ = scene
    rng = np.random.default_rng(3)
    points, labels = sample_pose(hand, truth, 2000, rng)
    resp, ll = kcgmm.e_step(hand, points, truth)
    assert resp.shape == (len(points), 16) and resp.dtype == np.float64
    np.testing.assert_allclose(resp.sum(axis=1), 1.0, atol=1e-12)
    assert (resp.argmax(axis=1) == labels).mean() > 0.9
    assert ll == pytest.approx(kcgmm.log_likelihood(hand, points, truth), rel=1e-6)


def test_empty_point_set_returns_the_start_with_a_warning(hand):
    start = hand.rest_pose()
    pose, report = kcgmm.fit(hand, np.zeros((0, 3), dtype=np.float32), start)
    np.testing.assert_array_equal(pose.centers, start.centers)
    assert report["iterations"] == 0 and any("empty" in w for w in report["warnings"])
