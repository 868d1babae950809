"""fit(), objective() and track() take every EmOptions/TrackOptions field, with the library's
defaults, and objective() is the objective fit() reports."""

import pathlib
import re

import numpy as np
import pytest

import kcgmm
from kcgmm_testing import sample_pose

# index_pip 125 and little_mcp -35 degrees: beyond their ranges ([0, 110], [-20, 90]),
# so the joint-limit term of the prior is not zero at these poses.
BENT = {"index_mcp": [30.0, 0.0], "index_pip": [125.0], "little_mcp": [-35.0, 0.0]}


@pytest.fixture(scope="module")
def bent():
    hand = kcgmm.load_model("hand")
    truth = kcgmm.forward_kinematics(hand, BENT)
    points, _ = sample_pose(hand, truth, 4000, np.random.default_rng(3))
    start = kcgmm.forward_kinematics(hand, {k: [a + 8.0 for a in v] for k, v in BENT.items()})
    return hand, points, start


@pytest.mark.parametrize("options", [{}, {"joint_limit_sigma": 0.1}, {"constraint_weight": 0.5},
                                     {"m_step": "paper", "max_iterations": 5}, {"joint_limit_sigma": 0.0}])
def test_objective_is_the_objective_fit_reports(bent, options):
    hand, points, start = bent
    pose, report = kcgmm.fit(hand, points, start, max_iterations=options.pop("max_iterations", 3), threads=1,
                             **options)
    f = kcgmm.objective(hand, points, pose, threads=1, **options)
    assert f["objective"] == pytest.approx(report["objective"], rel=1e-9, abs=1e-9)
    assert f["log_prior"] == pytest.approx(report["log_prior"], rel=1e-9, abs=1e-9)
    assert f["log_likelihood"] == pytest.approx(report["log_likelihood"], rel=1e-9, abs=1e-9)


def test_the_joint_limit_term_is_in_the_objective_at_a_bent_pose(bent):
    hand, points, start = bent
    with_limits = kcgmm.objective(hand, points, start)["log_prior"]
    without = kcgmm.objective(hand, points, start, joint_limit_sigma=0.0)["log_prior"]
    assert with_limits < without - 1.0  # the default sigma (0.035 rad) penalises the bent joints


def test_every_option_is_accepted_with_its_default(bent, tmp_path):
    hand, points, start = bent
    defaults = kcgmm.default_options()
    assert defaults["joint_limit_sigma"] == 0.035 and defaults["temporal_sigma"] == 0.0
    em = {k: v for k, v in defaults.items() if k not in (
        "first_frame", "max_frames", "frame_rate", "motion_prediction", "full_fit_when_lost", "lost_min_explained", "lost_max_limit",
        "lost_min_support", "max_points", "voxel_size") and not k.startswith(("recovery", "limb_"))}
    a = kcgmm.fit(hand, points, start, **em)
    b = kcgmm.fit(hand, points, start)
    assert a[1]["objective"] == b[1]["objective"]
    frames = [points, points]
    t1 = kcgmm.track(hand, frames, start, **defaults)
    t2 = kcgmm.track(hand, frames, start)
    assert [r["objective"] for _, r in t1] == [r["objective"] for _, r in t2]


def test_fit_takes_exactly_the_first_keywords_the_docs_count(bent):
    # default_options()'s docstring and docs/python.md say how many keywords
    # (EmOptions') fit() takes: the first N of default_options(), no other.
    hand, points, start = bent
    n = int(re.search(r"the first (\d+), EmOptions'", kcgmm.default_options.__doc__).group(1))
    docs = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    assert f"(the first {n}, `EmOptions`')" in docs
    keys = list(kcgmm.default_options())
    for key in keys[:n]:
        kcgmm.fit(hand, points, start, **{key: kcgmm.default_options()[key]})
    for key in keys[n:]:
        with pytest.raises(TypeError):
            kcgmm.fit(hand, points, start, **{key: kcgmm.default_options()[key]})


def test_options_the_old_module_could_not_set_change_the_fit(bent):
    hand, points, start = bent
    base = kcgmm.fit(hand, points, start, max_iterations=10)[1]
    loose = kcgmm.fit(hand, points, start, max_iterations=10, joint_limit_sigma=0.5)[1]
    assert loose["objective"] != base["objective"]
    # The temporal prior (anchored at the start) holds the segments back.
    held = kcgmm.fit(hand, points, start, max_iterations=10, temporal_sigma=0.0005)[0]
    free = kcgmm.fit(hand, points, start, max_iterations=10)[0]
    moved = lambda p: np.linalg.norm(p.centers - start.centers, axis=1).sum()
    assert moved(held) < moved(free)
    # Tracking and reading options too: the frames, and the points of each.
    few = kcgmm.track(hand, [points, points, points], start, first_frame=1, max_points=500, max_iterations=3)
    assert [r["frame"] for _, r in few] == [1, 2]
    assert all(r["points"] <= 500 < len(points) for _, r in few)


def test_unknown_or_mistyped_options_are_type_errors(bent):
    hand, points, start = bent
    with pytest.raises(TypeError, match="unexpected keyword argument 'tolerence'"):
        kcgmm.fit(hand, points, start, tolerence=1e-5)
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_frames'"):
        kcgmm.fit(hand, points, start, max_frames=2)  # a tracking option: track() only
    with pytest.raises(TypeError, match="max_iterations"):
        kcgmm.fit(hand, points, start, max_iterations="many")
    with pytest.raises(ValueError, match="max_iterations"):
        kcgmm.fit(hand, points, start, max_iterations=0)


def test_objective_refuses_the_terms_it_cannot_compute(bent):
    hand, points, start = bent
    with pytest.raises(ValueError, match="outlier"):
        kcgmm.objective(hand, points, start, outlier_weight=0.05)
    with pytest.raises(ValueError, match="temporal"):
        kcgmm.objective(hand, points, start, temporal_sigma=0.01)


def test_the_stubs_keywords_are_the_librarys_defaults():
    import ast
    import os
    tree = ast.parse(open(os.path.join(os.path.dirname(__file__), "..", "kcgmm.pyi")).read())
    defaults = kcgmm.default_options()
    em = list(defaults)[:15]
    for name, wanted in (("fit", em), ("objective", em), ("track", list(defaults))):
        node = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name)
        stub = {a.arg: ast.literal_eval(d) for a, d in zip(node.args.kwonlyargs, node.args.kw_defaults)
                if a.arg not in ("on_frame", "cameras", "silhouettes", "joints", "joints_pose", "later_joints",
                                 "convention_sides")}
        assert stub == {k: defaults[k] for k in wanted}, name
