"""Cross-check of the E-step against scikit-learn's GaussianMixture (covariance_type='full').

Same data (the float32 points, as float64 for sklearn), same parameters: means μ_i,
covariances R_i Λ_i R_iᵀ (Λ_i from the model's shapes), weights π_i. Joints play no part
in the E-step, so the hand model serves as a 16-component GMM with fixed shapes.
"""

import numpy as np
import pytest

import kcgmm
from kcgmm_testing import agreement, random_rotations, sample_pose, sklearn_mixture


def overlapping_pose(model, points, rng):
    """Random parameters with much overlap: centres at random data points, random
    rotations, random weights, so that many responsibilities lie strictly inside (0, 1)."""
    k = model.num_segments
    centers = points[rng.choice(len(points), k, replace=False)].astype(np.float64)
    return kcgmm.Pose(centers, random_rotations(k, rng), rng.dirichlet(np.full(k, 2.0)))


@pytest.fixture(scope="module")
def data():
    hand = kcgmm.load_model("hand")
    rng = np.random.default_rng(11)
    truth = kcgmm.forward_kinematics(hand, {"index_mcp": [40.0, 5.0], "thumb_cmc": [0.0, -30.0, 10.0]},
                                     root_center=[0.2, -0.1, 0.9])
    points, _ = sample_pose(hand, truth, 5000, rng)
    return hand, points, truth, overlapping_pose(hand, points, rng)


def test_sklearn_mixture_helper_reproduces_the_covariances(data):
    hand, _, truth, _ = data
    gm = sklearn_mixture(hand, truth)
    np.testing.assert_allclose(np.linalg.inv(gm.precisions_), gm.covariances_, rtol=1e-9)


@pytest.mark.parametrize("which", ["sampled_pose", "overlapping_pose"])
def test_double_e_step_matches_sklearn_responsibilities_and_log_likelihood(data, which):
    hand, points, truth, overlapping = data
    pose = truth if which == "sampled_pose" else overlapping
    a = agreement(hand, points, pose)
    assert a["mixed_points"] > 100  # the comparison is not only between 0s and 1s
    assert a["max_abs_resp"] < 1e-9
    assert a["max_rel_resp_above_1e-3"] < 1e-6
    assert a["max_abs_predict_proba"] < 1e-9
    assert a["rel_ll_double"] < 1e-9


@pytest.mark.parametrize("which", ["sampled_pose", "overlapping_pose"])
def test_float_e_step_log_likelihood_matches_sklearn_to_1e6_relative(data, which):
    hand, points, truth, overlapping = data
    pose = truth if which == "sampled_pose" else overlapping
    assert agreement(hand, points, pose)["rel_ll_float"] < 1e-6


def test_fit_report_log_likelihood_is_sklearns_score_at_the_returned_pose(data):
    """A plain fixed-shape GMM fit (constraint_weight=0): the report's log-likelihood is the
    one of the pose it returns, as sklearn scores that pose."""
    hand, points, _, _ = data
    start = kcgmm.forward_kinematics(hand, {"index_mcp": [35.0, 0.0]}, root_center=[0.2, -0.1, 0.9])
    pose, report = kcgmm.fit(hand, points, start, constraint_weight=0.0)
    ll_sk = sklearn_mixture(hand, pose).score_samples(points.astype(np.float64)).sum()
    assert report["log_prior"] == 0.0
    assert report["log_likelihood"] == pytest.approx(ll_sk, rel=1e-6)
