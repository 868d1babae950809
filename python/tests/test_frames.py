"""Frames from files: read_frame, and track over a directory of .binvox files."""

import numpy as np

import kcgmm


def write_binvox(path, occupied, translate, scale):
    """A d³ binvox file (header of voxel_grid.hpp; runs in x, z, y order, y fastest)."""
    d = occupied.shape[0]
    flat = np.transpose(occupied, (0, 2, 1)).reshape(-1).astype(np.uint8)  # [x][z][y]
    runs = bytearray()
    k = 0
    while k < len(flat):
        value, n = flat[k], 1
        while k + n < len(flat) and flat[k + n] == value and n < 255:
            n += 1
        runs += bytes([value, n])
        k += n
    header = f"#binvox 1\ndim {d} {d} {d}\ntranslate {translate[0]} {translate[1]} {translate[2]}\nscale {scale}\ndata\n"
    path.write_bytes(header.encode() + bytes(runs))


def voxel_frame(rng, d=8):
    occupied = rng.random((d, d, d)) < 0.3
    return occupied


def test_read_frame_returns_the_occupied_voxel_centres(tmp_path, rng):
    occupied = voxel_frame(rng)
    write_binvox(tmp_path / "f.binvox", occupied, (0.1, 0.2, 0.3), 0.08)
    points = kcgmm.read_frame(tmp_path / "f.binvox")
    assert len(points) == occupied.sum()
    assert points.voxel_size == 0.01
    expected = np.argwhere(occupied) * 0.01 + 0.005 + np.array([0.1, 0.2, 0.3])
    got = points.to_numpy().astype(np.float64)
    order = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
    np.testing.assert_allclose(order(got), order(expected), atol=1e-6)
    assert len(kcgmm.read_frame(tmp_path / "f.binvox", max_points=10)) <= 10


def test_track_reads_a_directory_in_natural_name_order(tmp_path, rng, hand):
    counts = {}
    for name in ("f10.binvox", "f9.binvox", "f1.binvox"):
        occupied = voxel_frame(rng)
        write_binvox(tmp_path / name, occupied, (-0.04, -0.04, -0.04), 0.08)
        counts[name] = int(occupied.sum())
    results = kcgmm.track(hand, tmp_path, hand.rest_pose(), max_iterations=2)
    names = [r["name"].rsplit("/", 1)[-1] for _, r in results]
    assert names == ["f1.binvox", "f9.binvox", "f10.binvox"]
    assert [r["points"] for _, r in results] == [counts[n] for n in names]
    # A list of paths and a glob give the same frames.
    paths = [tmp_path / n for n in names]
    assert [r["points"] for _, r in kcgmm.track(hand, paths, hand.rest_pose(), max_iterations=2)] == [counts[n] for n in names]
    globbed = kcgmm.track(hand, str(tmp_path / "f1*.binvox"), hand.rest_pose(), max_iterations=2)
    assert [r["name"].rsplit("/", 1)[-1] for _, r in globbed] == ["f1.binvox", "f10.binvox"]
