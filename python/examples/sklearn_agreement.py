"""Prints how closely kcgmm's E-step agrees with scikit-learn's GaussianMixture.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/sklearn_agreement.py

Same data and parameters as python/tests/test_sklearn.py (hand model, 5000 points sampled
inside a posed hand; once at the sampled pose, once at random overlapping parameters),
plus larger clouds, to show how the float32 path's error grows with N.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import kcgmm  # noqa: E402
from kcgmm_testing import agreement, sample_pose  # noqa: E402
from test_sklearn import overlapping_pose  # noqa: E402


def main():
    hand = kcgmm.load_model("hand")
    for total in (5000, 50000, 500000):
        rng = np.random.default_rng(11)
        truth = kcgmm.forward_kinematics(hand, {"index_mcp": [40.0, 5.0], "thumb_cmc": [0.0, -30.0, 10.0]},
                                         root_center=[0.2, -0.1, 0.9])
        points, _ = sample_pose(hand, truth, total, rng)
        for label, pose in (("sampled pose", truth), ("overlapping", overlapping_pose(hand, points, rng))):
            a = agreement(hand, points, pose)
            print(f"N={a['points']:7d} K={a['components']} {label:13s} "
                  f"max|Δα|={a['max_abs_resp']:.2e} max rel Δα(α>1e-3)={a['max_rel_resp_above_1e-3']:.2e} "
                  f"rel ΔLL double={a['rel_ll_double']:.2e} float={a['rel_ll_float']:.2e} "
                  f"(LL={a['ll_sklearn']:.6g}, {a['mixed_points']} mixed points)")


if __name__ == "__main__":
    main()
