#!/usr/bin/python3
"""Converts an anipose / Pose2Sim / FreeMoCap calibration (TOML) to kcgmm's cameras.json.

A stop-gap until `kcgmm` reads the TOML itself: each camera table gives `name`,
`size` = [width, height], `matrix` = K, `distortions` = k1 k2 p1 p2 [k3],
`rotation` = Rodrigues vector world->camera, `translation` (metres here) and
`fisheye`; the [metadata] table is skipped. cameras.json uses the same OpenCV
convention x_cam = R x_world + t, so R is the Rodrigues vector's matrix and t is
the translation, unchanged.

Usage: toml-to-cameras.py Calib_scene.toml cameras.json [--units-scale S]
(S multiplies the translations: 0.001 for a calibration in millimetres).
"""
import json
import math
import sys
import tomllib


def rodrigues(r):
    theta = math.sqrt(sum(v * v for v in r))
    if theta < 1e-12:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    k = [v / theta for v in r]
    c, s, C = math.cos(theta), math.sin(theta), 1 - math.cos(theta)
    x, y, z = k
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    scale = float(argv[argv.index("--units-scale") + 1]) if "--units-scale" in argv else 1.0
    with open(argv[1], "rb") as f:
        calibration = tomllib.load(f)
    cameras = []
    for key, table in calibration.items():
        if key == "metadata":
            continue
        for field in ("name", "size", "matrix", "distortions", "rotation", "translation"):
            if field not in table:
                sys.exit(f"{argv[1]}: camera [{key}]: missing key '{field}'")
        if table.get("fisheye", False):
            sys.exit(f"{argv[1]}: camera [{key}]: fisheye cameras are not supported")
        if len(table["rotation"]) != 3:
            sys.exit(f"{argv[1]}: camera [{key}]: 'rotation' is not a Rodrigues vector (3 numbers)")
        dist = list(table["distortions"]) + [0.0] * (5 - len(table["distortions"]))
        cameras.append({
            "name": table["name"],
            "width": int(round(table["size"][0])),
            "height": int(round(table["size"][1])),
            "K": table["matrix"],
            "dist": dist[:5],
            "R": rodrigues(table["rotation"]),
            "t": [scale * v for v in table["translation"]],
        })
    with open(argv[2], "w") as f:
        json.dump({"cameras": cameras}, f, indent=1)
    print(f"{len(cameras)} cameras -> {argv[2]}")


if __name__ == "__main__":
    main(sys.argv)
