#!/usr/bin/env /usr/bin/python3
"""EM per iteration: kcgmm against scikit-learn's GaussianMixture on the same points (issue 5).

    /usr/bin/python3 scripts/bench-sklearn.py [--build build] [--points 100000] [--components 16]

`kcgmm bench em --save DIR` draws N points from K elongated blobs (deterministic seed),
writes them (DIR/points.npy) with the start means, covariances and weights
(DIR/start.json) and times its own EM iterations (E-step + statistics + default
M-step) in the same run. scikit-learn's GaussianMixture(covariance_type='full') then
starts from the same means, weights and precisions; its time per iteration is
(T(1 + m iterations) - T(1 iteration)) / m, so its initialisation and final E-step
cancel. OpenCV's cv::ml::EM is timed as well when python3-opencv is installed.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np


def kcgmm_em(binary, points, components, iterations, threads, save=None):
    cmd = [binary, "bench", "em", "--points", str(points), "--components", str(components),
           "--iterations", str(iterations), "--threads", str(threads), "--json"]
    if save:
        cmd += ["--save", save]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def best_of(repeats, f):
    return min(f() for _ in range(repeats))


def sklearn_per_iteration(X, start, iterations, repeats):
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.mixture import GaussianMixture

    means = np.asarray(start["means"])
    precisions = np.linalg.inv(np.asarray(start["covariances"]))
    weights = np.asarray(start["weights"])

    def fit_seconds(max_iter):
        gm = GaussianMixture(n_components=len(means), covariance_type="full", max_iter=max_iter, tol=0.0,
                             init_params="random_from_data", means_init=means, weights_init=weights,
                             precisions_init=precisions, random_state=0)
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gm.fit(X)
        return time.perf_counter() - t, gm

    def per_iteration():
        t1, _ = fit_seconds(1)
        tm, gm = fit_seconds(1 + iterations)
        return (tm - t1) / iterations, gm

    results = [per_iteration() for _ in range(repeats)]
    seconds, gm = min(results, key=lambda r: r[0])
    return seconds, gm


def opencv_per_iteration(X, start, iterations):
    import cv2

    means = np.asarray(start["means"], dtype=np.float64)
    covs = [np.asarray(c, dtype=np.float64) for c in start["covariances"]]
    weights = np.asarray(start["weights"], dtype=np.float64)

    def fit_seconds(max_iter):
        em = cv2.ml.EM_create()
        em.setClustersNumber(len(means))
        em.setCovarianceMatrixType(cv2.ml.EM_COV_MAT_GENERIC)
        em.setTermCriteria((cv2.TERM_CRITERIA_COUNT, max_iter, 0.0))
        t = time.perf_counter()
        em.trainE(X.astype(np.float64), means, covs, weights)
        return time.perf_counter() - t

    return (fit_seconds(1 + iterations) - fit_seconds(1)) / iterations


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(here, "..", "build"), help="build directory holding bin/kcgmm")
    ap.add_argument("--points", type=int, default=100000)
    ap.add_argument("--components", type=int, default=16)
    ap.add_argument("--iterations", type=int, default=10, help="EM iterations timed on each side")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many timings")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()

    binary = os.path.join(args.build, "bin", "kcgmm")
    if not os.access(binary, os.X_OK):
        sys.exit(f"bench-sklearn: error: {binary}: not found; build first (cmake --build {args.build} --target kcgmm-cli)")
    N, K = args.points, args.components
    with tempfile.TemporaryDirectory() as tmp:
        first = kcgmm_em(binary, N, K, args.iterations, 1, save=tmp)
        X = np.load(os.path.join(tmp, "points.npy"))
        with open(os.path.join(tmp, "start.json")) as f:
            start = json.load(f)
    ours = {}
    for threads in (1, 2):
        runs = [first] if threads == 1 else []
        runs += [kcgmm_em(binary, N, K, args.iterations, threads) for _ in range(args.repeats - len(runs))]
        ours[threads] = min(r["ms_per_iteration"] for r in runs) / 1e3

    import sklearn
    X64 = X.astype(np.float64)
    sk_seconds, gm = sklearn_per_iteration(X64, start, args.iterations, args.repeats)
    sk32_seconds, _ = sklearn_per_iteration(X, start, args.iterations, 1)
    sk_best = min(sk_seconds, sk32_seconds)
    threads_note = ""
    try:
        from threadpoolctl import threadpool_info
        threads_note = ", ".join(f"{i['internal_api']} {i['num_threads']} threads" for i in threadpool_info())
    except ImportError:
        pass

    cv_seconds = None
    try:
        import cv2  # noqa: F401
        cv_seconds = opencv_per_iteration(X, start, args.iterations)
    except ImportError:
        pass

    result = {
        "points": N, "components": K, "iterations": args.iterations,
        "kcgmm_ms_per_iteration_1_thread": 1e3 * ours[1], "kcgmm_ms_per_iteration_2_threads": 1e3 * ours[2],
        "kcgmm_instruction_set": first["instruction_set"],
        "sklearn_version": sklearn.__version__, "sklearn_ms_per_iteration_float64": 1e3 * sk_seconds,
        "sklearn_ms_per_iteration_float32": 1e3 * sk32_seconds, "sklearn_threads": threads_note,
        "ratio_1_thread": sk_best / ours[1], "ratio_2_threads": sk_best / ours[2],
        "opencv_ms_per_iteration": None if cv_seconds is None else 1e3 * cv_seconds,
    }
    if args.json:
        print(json.dumps(result))
        return
    print(f"EM iteration, N = {N} points, K = {K} elongated blobs (full covariance), best of {args.repeats}:")
    print(f"  kcgmm (E-step {first['instruction_set']}), 1 thread : {1e3 * ours[1]:9.2f} ms")
    print(f"  kcgmm (E-step {first['instruction_set']}), 2 threads: {1e3 * ours[2]:9.2f} ms")
    print(f"  scikit-learn {sklearn.__version__} GaussianMixture, float64: {1e3 * sk_seconds:9.2f} ms  ({threads_note})")
    print(f"  scikit-learn {sklearn.__version__} GaussianMixture, float32: {1e3 * sk32_seconds:9.2f} ms")
    if cv_seconds is None:
        print("  OpenCV cv::ml::EM: not timed (python3-opencv not installed)")
    else:
        print(f"  OpenCV cv::ml::EM: {1e3 * cv_seconds:9.2f} ms  ({cv_seconds / ours[2]:.0f}x kcgmm 2 threads)")
    print(f"  ratio scikit-learn (faster of float64/float32) / kcgmm: {sk_best / ours[1]:.0f}x (1 thread), "
          f"{sk_best / ours[2]:.0f}x (2 threads); target >= 50x")


if __name__ == "__main__":
    main()
