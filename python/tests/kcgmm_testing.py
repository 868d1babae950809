"""Helpers shared by the Python tests (and python/examples/sklearn_agreement.py)."""

import numpy as np


def sample_segment(segment, n, rng):
    """n points uniformly inside a segment's solid, in the segment's own frame."""
    shape = segment["shape"]
    half = np.asarray(shape["half_extents"], dtype=float)
    out = np.empty((0, 3))
    while len(out) < n:
        box = rng.uniform(-half, half, size=(2 * n + 16, 3))
        if shape["type"] == "box":
            keep = np.ones(len(box), dtype=bool)
        elif shape["type"] == "ellipsoid":
            keep = ((box / half) ** 2).sum(axis=1) <= 1.0
        else:  # cylinder: elliptic cross-section across the axis
            axis = "xyz".index(shape["axis"])
            across = [k for k in range(3) if k != axis]
            keep = ((box[:, across] / half[across]) ** 2).sum(axis=1) <= 1.0
        out = np.vstack([out, box[keep]])
    return out[:n]


def sample_pose(model, pose, total, rng):
    """About `total` points uniformly inside the posed model (count per segment by volume).

    Returns an (N, 3) float32 array and the segment index of every point."""
    volumes = np.array([s["shape"]["volume"] for s in model.segments])
    counts = np.maximum(1, np.round(total * volumes / volumes.sum()).astype(int))
    points, labels = [], []
    for i, (segment, count) in enumerate(zip(model.segments, counts)):
        local = sample_segment(segment, count, rng)
        points.append(local @ pose.rotations[i].T + pose.centers[i])
        labels.append(np.full(count, i))
    return np.ascontiguousarray(np.vstack(points), dtype=np.float32), np.concatenate(labels)


def random_rotations(k, rng):
    """k rotation matrices uniformly distributed on SO(3) (QR of Gaussian matrices)."""
    out = np.empty((k, 3, 3))
    for i in range(k):
        q, r = np.linalg.qr(rng.normal(size=(3, 3)))
        q = q * np.sign(np.diag(r))
        if np.linalg.det(q) < 0:
            q[:, 0] = -q[:, 0]
        out[i] = q
    return out


def sklearn_mixture(model, pose):
    """A scikit-learn GaussianMixture carrying exactly the pose's parameters:
    means μ_i, covariances R_i Λ_i R_iᵀ, weights π_i (covariance_type='full')."""
    from sklearn.mixture import GaussianMixture

    cov = pose.covariances(model)
    k = len(pose)
    gm = GaussianMixture(n_components=k, covariance_type="full")
    gm.weights_ = pose.weights.copy()
    gm.means_ = pose.centers.copy()
    gm.covariances_ = cov
    # sklearn's convention: precisions_cholesky_[k] = inv(cholesky(cov_k, lower)).T,
    # so that precision_k = P P^T.
    chol = np.linalg.cholesky(cov)
    gm.precisions_cholesky_ = np.stack([np.linalg.inv(c).T for c in chol])
    gm.precisions_ = np.stack([p @ p.T for p in gm.precisions_cholesky_])
    return gm


def agreement(model, points, pose):
    """Our E-step against scikit-learn's on the same data and parameters."""
    import kcgmm

    gm = sklearn_mixture(model, pose)
    x = points.astype(np.float64)
    _, log_resp = gm._estimate_log_prob_resp(x)
    resp_sk = np.exp(log_resp)
    ll_sk = gm.score_samples(x).sum()
    resp, ll_double = kcgmm.e_step(model, points, pose)
    ll_float = kcgmm.log_likelihood(model, points, pose)
    big = resp_sk > 1e-3
    return {
        "points": len(points),
        "components": len(pose),
        "max_abs_resp": float(np.abs(resp - resp_sk).max()),
        "max_rel_resp_above_1e-3": float((np.abs(resp - resp_sk)[big] / resp_sk[big]).max()),
        "max_abs_predict_proba": float(np.abs(resp - gm.predict_proba(x)).max()),
        "ll_sklearn": float(ll_sk),
        "rel_ll_double": float(abs(ll_double - ll_sk) / abs(ll_sk)),
        "rel_ll_float": float(abs(ll_float - ll_sk) / abs(ll_sk)),
        "mixed_points": int(((resp_sk > 0.05) & (resp_sk < 0.95)).any(axis=1).sum()),
    }
