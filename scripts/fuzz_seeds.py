"""Seeds for scripts/fuzz.sh: one real binvox frame (kcgmm synth) written in
every other frame format, as docs/input-formats.md's examples do; a real
cameras.json written as a TOML calibration and as EasyMocap intri.yml/extri.yml
(one input, split at "---extri---" as fuzz/fuzz_easymocap.cpp does); batch
manifests naming the files fuzz/fuzz_manifest.cpp lays out.

    /usr/bin/python3 scripts/fuzz_seeds.py FRAME.binvox CAMERAS.json SEEDS_DIR
"""
import json
import os
import struct
import sys
import zlib

import numpy as np
from scipy.spatial.transform import Rotation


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


def opencv_matrix(key, rows, cols, values):
    data = ", ".join(repr(float(v)) for v in np.ravel(values))
    return f"{key}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n   data: [ {data} ]\n"


def calibrations(cameras_json, out):
    cameras = json.load(open(cameras_json))["cameras"]
    for d in ("toml", "easymocap", "manifest"):
        os.makedirs(os.path.join(out, d), exist_ok=True)
    toml = []
    intri = ["%YAML:1.0\n---\nnames:\n"] + [f'   - "{c["name"]}"\n' for c in cameras]
    extri = list(intri)
    for c in cameras:
        K, R, t, dist = np.array(c["K"]), np.array(c["R"]), np.array(c["t"]), c.get("dist", [0, 0, 0, 0, 0])
        rvec = Rotation.from_matrix(R).as_rotvec()
        toml.append(f'[{c["name"]}]\nname = "{c["name"]}"\nsize = [ {c["width"]}, {c["height"]}]\n'
                    f"matrix = {[list(map(float, row)) for row in K]}\ndistortions = {list(map(float, dist[:4]))}\n"
                    f"rotation = {list(map(float, rvec))}\ntranslation = {list(map(float, t))}\nfisheye = false\n\n")
        intri += [opencv_matrix(f'K_{c["name"]}', 3, 3, K), opencv_matrix(f'dist_{c["name"]}', 1, len(dist), dist),
                  f'H_{c["name"]}: {c["height"]}\nW_{c["name"]}: {c["width"]}\n']
        extri += [opencv_matrix(f'R_{c["name"]}', 3, 1, rvec), opencv_matrix(f'Rot_{c["name"]}', 3, 3, R),
                  opencv_matrix(f'T_{c["name"]}', 3, 1, t)]
    toml.append("[metadata]\nadjusted = false\nerror = 0.0\n")
    open(os.path.join(out, "toml", "cameras.toml"), "w").write("".join(toml))
    open(os.path.join(out, "easymocap", "intri-extri.yml"), "w").write("".join(intri) + "---extri---\n" + "".join(extri))
    open(os.path.join(out, "easymocap", "intri-only.yml"), "w").write("".join(intri))
    manifests = {
        "frames.csv": "# frames\nname,model,frames,init,truth,max-iterations,tolerance,no-calibrate,first,count\n"
                      "a,hand,seq/frames,seq/init.json,seq/truth.jsonl,7,1e-5,true,0,10\n\"b\", body ,seq/frames,seq/init.json,,,,,,\n",
        "carve.csv": "name,model,cameras,silhouettes,init,voxel,min-views,bounds\n"
                     "c,hand,seq/cameras.json,seq/silhouettes,seq/init.json,0.01,2,\"-1,-1,0,1,1,2\"\n",
        "options.csv": "name,model,frames,init,m-step,constraint-weight,joint-limit-sigma,temporal-sigma,max-points,voxel-size,relative-to\n"
                       "d,hand,seq/frames/000000.xyz,seq/init.json,gauss-newton,10,0.1,0.05,5000,0.01,auto\n",
    }
    for name, text in manifests.items():
        open(os.path.join(out, "manifest", name), "w").write(text)


def png(path, width, height, colour_type, bit_depth, rows, palette=None, trns=None):
    """A PNG written by hand (no imaging library in Debian's python3 here)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + row for row in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
    if palette:
        out += chunk(b"PLTE", palette)
    if trns:
        out += chunk(b"tRNS", trns)
    out += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    open(path, "wb").write(out)


def images(out):
    """PNGs of every colour type read_png meets: grey 1/8/16 bit, grey+alpha,
    RGB, RGBA, palette with transparency; a disc on a plain background."""
    d = os.path.join(out, "png")
    os.makedirs(d, exist_ok=True)
    w = h = 24
    inside = [[(x - 12) ** 2 + (y - 12) ** 2 < 64 for x in range(w)] for y in range(h)]
    grey = [bytes(255 if v else 0 for v in row) for row in inside]
    png(os.path.join(d, "grey8.png"), w, h, 0, 8, grey)
    png(os.path.join(d, "grey16.png"), w, h, 0, 16, [bytes(b for v in row for b in ((255, 255) if v else (0, 0))) for row in inside])
    png(os.path.join(d, "grey1.png"), w, h, 0, 1, [bytes(int("".join("1" if v else "0" for v in row[i:i + 8]), 2) for i in range(0, w, 8)) for row in inside])
    png(os.path.join(d, "grey-alpha.png"), w, h, 4, 8, [bytes(b for v in row for b in ((200, 255) if v else (0, 0))) for row in inside])
    png(os.path.join(d, "rgb.png"), w, h, 2, 8, [bytes(b for v in row for b in ((250, 40, 30) if v else (10, 90, 10))) for row in inside])
    png(os.path.join(d, "rgba.png"), w, h, 6, 8, [bytes(b for v in row for b in ((250, 40, 30, 255) if v else (10, 90, 10, 0))) for row in inside])
    png(os.path.join(d, "palette.png"), w, h, 3, 8, [bytes(1 if v else 0 for v in row) for row in inside],
        palette=bytes([0, 0, 0, 255, 255, 255]), trns=bytes([0]))


def main():
    frame, cameras_json, out = sys.argv[1], sys.argv[2], sys.argv[3]
    calibrations(cameras_json, out)
    images(out)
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
