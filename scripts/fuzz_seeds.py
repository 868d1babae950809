"""Seed frames for scripts/fuzz.sh: one real binvox frame (kcgmm synth) written
in every other frame format, as docs/input-formats.md's examples do.

    /usr/bin/python3 scripts/fuzz_seeds.py FRAME.binvox SEEDS_DIR
"""
import os
import sys

import numpy as np


def read_binvox(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"#binvox 1"
        dims = translate = scale = None
        while True:
            line = f.readline().strip()
            if line.startswith(b"dim"):
                dims = [int(v) for v in line.split()[1:]]
            elif line.startswith(b"translate"):
                translate = np.array([float(v) for v in line.split()[1:]])
            elif line.startswith(b"scale"):
                scale = float(line.split()[1])
            elif line == b"data":
                break
        runs = np.frombuffer(f.read(), dtype=np.uint8).reshape(-1, 2)
    flat = np.repeat(runs[:, 0], runs[:, 1]).astype(bool)
    grid = flat.reshape(dims[0], dims[1], dims[2])  # binvox order x, z, y
    voxel = scale / max(dims)
    x, z, y = np.nonzero(grid)
    points = translate + voxel * (np.stack([x, y, z], axis=1) + 0.5)
    return grid.transpose(0, 2, 1), voxel, translate, points.astype(np.float32)


def main():
    frame, out = sys.argv[1], sys.argv[2]
    grid, voxel, origin, points = read_binvox(frame)
    for d in ("npy", "ply", "xyz", "csv", "vdb"):
        os.makedirs(os.path.join(out, d), exist_ok=True)
    np.save(os.path.join(out, "npy", "points.npy"), points)
    np.save(os.path.join(out, "npy", "points64.npy"), points.astype(np.float64))
    np.save(os.path.join(out, "npy", "grid.npy"), grid)
    np.save(os.path.join(out, "npy", "grid_fortran.npy"), np.asfortranarray(grid.astype(np.uint8)))
    head = f"ply\nformat {{}} 1.0\nelement vertex {len(points)}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    with open(os.path.join(out, "ply", "ascii.ply"), "w") as f:
        f.write(head.format("ascii"))
        np.savetxt(f, points, fmt="%.6f")
    with open(os.path.join(out, "ply", "binary.ply"), "wb") as f:
        f.write(head.format("binary_little_endian").encode())
        f.write(points.astype("<f4").tobytes())
    with open(os.path.join(out, "ply", "big.ply"), "wb") as f:
        f.write(head.format("binary_big_endian").encode())
        f.write(points.astype(">f4").tobytes())
    np.savetxt(os.path.join(out, "xyz", "points.xyz"), points[:400], fmt="%.6f", header="hand frame", comments="# ")
    np.savetxt(os.path.join(out, "csv", "points.csv"), points[:400], fmt="%.6f", delimiter=",", header="x,y,z", comments="")
    try:
        import pyopenvdb as vdb
    except ImportError:
        print("fuzz_seeds.py: no pyopenvdb (python3-openvdb): no .vdb seed", file=sys.stderr)
        return
    g = vdb.FloatGrid()
    g.name = "density"
    g.transform = vdb.createLinearTransform(voxelSize=voxel)
    acc = g.getAccessor()
    for p in np.floor((points - origin) / voxel).astype(int)[:2000]:
        acc.setValueOn(tuple(int(v) for v in p), 1.0)
    vdb.write(os.path.join(out, "vdb", "frame.vdb"), grids=[g])
    ls = vdb.FloatGrid.createLevelSetSphere(radius=0.05, voxelSize=voxel) if hasattr(vdb.FloatGrid, "createLevelSetSphere") else None
    if ls is not None:
        ls.name = "sphere"
        vdb.write(os.path.join(out, "vdb", "sphere.vdb"), grids=[ls])


if __name__ == "__main__":
    main()
