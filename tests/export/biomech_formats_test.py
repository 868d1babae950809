#!/usr/bin/env python3
"""kcgmm export --to c3d / trc with --lowpass, checked by readers written here from
the specs (not kcgmm's code):

  * C3D: the header block (byte offsets 0, 1, 2, 4, 6, 8, 12, 16, 20), the
    parameter section at the block the header names (its 4-byte header, every
    group and parameter walked by its offsets), POINT USED/FRAMES/LABELS/UNITS/
    RATE/SCALE/DATA_START, the float data at DATA_START, a gap's residual -1;
    the points equal the TRC's (--up z, same units) to float precision.
  * low-pass: kcgmm's --lowpass equals scipy.signal.filtfilt(b, a, x) with
    (b, a) = scipy.signal.butter(order, Wn) at the two-pass-corrected cutoff,
    run separately on the runs between gaps (padlen = min(3 (order + 1), n - 1));
    the gap stays empty; a sinusoid at the cutoff keeps 1/sqrt(2) of its amplitude.

Usage: biomech_formats_test.py --kcgmm BIN --fixture BIN --work DIR
"""
import argparse
import json
import math
import os
import shutil
import struct
import subprocess
import sys

import numpy as np
import scipy.signal

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    result = subprocess.run(list(args), capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("command failed: %s\n%s" % (" ".join(args), result.stderr))
    return result


def read_trc(path):
    """Markers -> array [frames, markers, 3] (NaN where the cells are empty)."""
    with open(path) as f:
        lines = f.read().split("\n")
    names = lines[3].split("\t")[2::3]
    rows = [l.split("\t") for l in lines[6:] if l]
    data = np.full((len(rows), len(names), 3), np.nan)
    times = []
    for i, r in enumerate(rows):
        times.append(float(r[1]))
        for k in range(len(names)):
            cells = r[2 + 3 * k: 5 + 3 * k]
            if all(cells):
                data[i, k] = [float(c) for c in cells]
    return names, np.array(times), data


def read_c3d(path):
    """A C3D reader from the C3D User Guide (Intel, float or int16 data)."""
    with open(path, "rb") as f:
        b = f.read()
    check(len(b) % 512 == 0, "C3D size is a whole number of 512-byte blocks")
    header = {
        "parameter_block": b[0], "key": b[1],
        "points": struct.unpack_from("<h", b, 2)[0],
        "analog": struct.unpack_from("<h", b, 4)[0],
        "first": struct.unpack_from("<H", b, 6)[0],
        "last": struct.unpack_from("<H", b, 8)[0],
        "scale": struct.unpack_from("<f", b, 12)[0],
        "data_start": struct.unpack_from("<h", b, 16)[0],
        "analog_per_frame": struct.unpack_from("<h", b, 18)[0],
        "rate": struct.unpack_from("<f", b, 20)[0],
    }
    p = (header["parameter_block"] - 1) * 512
    section = {"blocks": b[p + 2], "processor": b[p + 3]}
    groups, params = {}, {}
    at = p + 4
    while True:
        n = abs(struct.unpack_from("<b", b, at)[0])
        gid = struct.unpack_from("<b", b, at + 1)[0]
        if n == 0:
            break
        name = b[at + 2: at + 2 + n].decode("ascii")
        off_at = at + 2 + n
        nxt = struct.unpack_from("<h", b, off_at)[0]
        if gid < 0:
            groups[-gid] = name
        else:
            kind = struct.unpack_from("<b", b, off_at + 2)[0]
            ndim = b[off_at + 3]
            dims = list(b[off_at + 4: off_at + 4 + ndim])
            count = int(np.prod(dims)) if dims else 1
            data = b[off_at + 4 + ndim: off_at + 4 + ndim + count * abs(kind)]
            if kind == -1:
                value = data.decode("ascii")
                if ndim == 2:
                    value = [value[i * dims[0]:(i + 1) * dims[0]].rstrip() for i in range(dims[1])]
                else:
                    value = value.rstrip()
            elif kind == 2:
                value = list(struct.unpack("<%dh" % count, data))
            elif kind == 4:
                value = list(struct.unpack("<%df" % count, data))
            else:
                value = list(data)
            params[(gid, name)] = (value, dims)
        if nxt == 0:
            break
        at = off_at + nxt
    named = {groups[g] + ":" + n: v for (g, n), v in params.items()}
    used = named["POINT:USED"][0][0]
    frames = named["POINT:FRAMES"][0][0] & 0xFFFF
    start = named["POINT:DATA_START"][0][0]
    scale = named["POINT:SCALE"][0][0]
    words = np.frombuffer(b, dtype="<f4", count=frames * used * 4, offset=(start - 1) * 512).reshape(frames, used, 4) \
        if scale < 0 else None
    return header, section, named, words


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--kcgmm", required=True)
    ap.add_argument("--fixture", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    run(a.fixture, "body", "90", "5", a.work)
    rate, cutoff, order = 30.0, 3.0, 4
    # Every joint and site oscillates along x at the cutoff on top of the random
    # motion; frame 40 is empty (a gap of the tracker).
    records = [json.loads(l) for l in open(os.path.join(a.work, "poses.jsonl"))]
    for r in records:
        t = r["frame"] / rate
        r["time"] = t
        for name, p in r["joints"].items():
            p[0] += 0.05 * math.sin(2 * math.pi * cutoff * t)
    records[40]["empty"] = True
    poses = os.path.join(a.work, "poses_timed.jsonl")
    with open(poses, "w") as f:
        for r in records:
            f.write(json.dumps(r) + "\n")

    def export(to, out, *extra):
        path = os.path.join(a.work, out)
        run(a.kcgmm, "export", "--poses", poses, "--to", to, "--out", path, "-q", *extra)
        return path

    # ---- low-pass against scipy -------------------------------------------
    names, times, raw = read_trc(export("trc", "raw.trc", "--up", "z"))
    _, _, filtered = read_trc(export("trc", "low.trc", "--up", "z", "--lowpass", str(cutoff)))
    check(np.allclose(times, np.arange(90) / rate, atol=1e-12), "TRC Time column is frame / 30 Hz from \"time\"")
    check(np.all(np.isnan(raw[40])) and np.all(np.isnan(filtered[40])), "the empty frame 40 stays a gap")
    # The cutoff corrected for two passes: tan(w_c/2) = tan(pi fc/fs) / (sqrt(2)-1)^(1/(2N)).
    wn = 2 / math.pi * math.atan(math.tan(math.pi * cutoff / rate) / (math.sqrt(2) - 1) ** (1 / (2 * order)))
    b, a_coef = scipy.signal.butter(order, wn)
    worst = 0.0
    for run_slice in (slice(0, 40), slice(41, 90)):
        x = raw[run_slice]
        n = x.shape[0]
        expected = scipy.signal.filtfilt(b, a_coef, x, axis=0, padtype="odd", padlen=min(3 * (order + 1), n - 1))
        worst = max(worst, float(np.max(np.abs(expected - filtered[run_slice]))))
    print("max |kcgmm --lowpass - scipy.signal.filtfilt| = %.3g m" % worst)
    check(worst < 1e-9, "low-pass equals scipy.signal.filtfilt within 1e-9 m (got %.3g)" % worst)
    # ---- the poses format: the same filter on joints, centres, rotations ------
    low_poses = [json.loads(l) for l in open(export("poses", "low.jsonl", "--lowpass", str(cutoff)))]
    check(len(low_poses) == len(records), "--to poses writes one record per record")
    check(all(abs(r["time"] - r["frame"] / rate) < 1e-12 for r in low_poses), "--to poses keeps \"time\"")
    order_names = [n for n in names]
    joints = np.array([[r["joints"][n] for n in order_names] for r in low_poses])
    worst = float(np.nanmax(np.abs(np.delete(joints, 40, axis=0) - np.delete(filtered, 40, axis=0))))
    check(worst < 1e-12, "--to poses joints equal the TRC's low-passed markers (got %.3g)" % worst)
    check(low_poses[40]["joints"] == low_poses[39]["joints"], "the empty frame 40 carries frame 39's filtered pose")
    segments = sorted(records[0]["segments"])
    centers = np.array([[r["segments"][s]["center"] for s in segments] for r in records], float)
    rotations = np.array([[r["segments"][s]["rotation"] for s in segments] for r in records], float)
    got_c = np.array([[r["segments"][s]["center"] for s in segments] for r in low_poses], float)
    got_r = np.array([[r["segments"][s]["rotation"] for s in segments] for r in low_poses], float)
    worst_c = worst_r = 0.0
    for run_slice in (slice(0, 40), slice(41, 90)):
        n = run_slice.stop - run_slice.start
        pad = min(3 * (order + 1), n - 1)
        c = scipy.signal.filtfilt(b, a_coef, centers[run_slice], axis=0, padtype="odd", padlen=pad)
        worst_c = max(worst_c, float(np.max(np.abs(c - got_c[run_slice]))))
        m = scipy.signal.filtfilt(b, a_coef, rotations[run_slice], axis=0, padtype="odd", padlen=pad)
        u, _, vt = np.linalg.svd(m.reshape(-1, 3, 3))
        d = np.sign(np.linalg.det(u @ vt))
        nearest = u @ (np.eye(3) * np.stack([np.ones_like(d), np.ones_like(d), d], -1)[..., None, :]) @ vt
        worst_r = max(worst_r, float(np.max(np.abs(nearest.reshape(m.shape) - got_r[run_slice]))))
    print("--to poses: max |centre - scipy| = %.3g m, |rotation - nearest rotation of scipy's| = %.3g"
          % (worst_c, worst_r))
    check(worst_c < 1e-9, "segment centres equal scipy.signal.filtfilt within 1e-9 m (got %.3g)" % worst_c)
    check(worst_r < 1e-9, "rotations are the nearest rotations to scipy's filtered matrices (got %.3g)" % worst_r)
    check(all(r["filter"] == "zero-lag Butterworth low-pass, %g Hz, order %d" % (cutoff, order) for r in low_poses),
          "every filtered record says how in \"filter\"")
    # Gain at the cutoff: the sinusoid's amplitude in the middle of the long run.
    # The random motion underneath is removed by comparing with the same file
    # without the sinusoid.
    for r in records:
        t = r["frame"] / rate
        for name, p in r["joints"].items():
            p[0] -= 0.05 * math.sin(2 * math.pi * cutoff * t)
    with open(poses, "w") as f:
        for r in records:
            f.write(json.dumps(r) + "\n")
    _, _, base = read_trc(export("trc", "base_low.trc", "--up", "z", "--lowpass", str(cutoff)))
    middle = slice(57, 74)
    wave = filtered[middle, 0, 0] - base[middle, 0, 0]
    t = times[middle]
    fit = np.linalg.lstsq(np.c_[np.sin(2 * math.pi * cutoff * t), np.cos(2 * math.pi * cutoff * t)], wave, rcond=None)[0]
    gain = math.hypot(*fit) / 0.05
    print("two-pass gain at the %.1f Hz cutoff: %.4f (1/sqrt(2) = %.4f)" % (cutoff, gain, 1 / math.sqrt(2)))
    check(abs(gain - 1 / math.sqrt(2)) < 0.01, "two-pass gain at the cutoff is -3 dB (got %.4f)" % gain)

    # ---- C3D read from the spec --------------------------------------------
    _, _, trc_mm = read_trc(export("trc", "mm.trc", "--up", "z", "--units", "mm"))
    header, section, p, words = read_c3d(export("c3d", "walk.c3d", "--units", "mm"))
    M = len(names)
    check(header["parameter_block"] == 2, "header byte 0: parameters start in block 2")
    check(header["key"] == 0x50, "header byte 1: 0x50")
    check(header["points"] == M, "header word at byte 2: %d points" % M)
    check(header["analog"] == 0, "header word at byte 4: no analog")
    check(header["first"] == 1 and header["last"] == 90, "header words at bytes 6, 8: frames 1..90")
    check(header["scale"] < 0, "header float at byte 12: negative scale (float data)")
    check(abs(header["rate"] - 30) < 1e-6, "header float at byte 20: 30 Hz")
    check(section["processor"] == 84, "parameter section byte 3: Intel (84)")
    check(header["data_start"] == 2 + section["blocks"], "DATA_START follows the parameter blocks")
    check(p["POINT:USED"][0] == [M], "POINT:USED")
    check(p["POINT:FRAMES"][0] == [90], "POINT:FRAMES")
    check(p["POINT:DATA_START"][0] == [header["data_start"]], "POINT:DATA_START equals the header's")
    check(p["POINT:SCALE"][0][0] < 0, "POINT:SCALE negative (float)")
    check(abs(p["POINT:RATE"][0][0] - 30) < 1e-6, "POINT:RATE")
    check(p["POINT:UNITS"][0] == "mm", "POINT:UNITS mm")
    check(p["POINT:LABELS"][0] == names, "POINT:LABELS are the TRC's markers in order")
    check(words is not None and words.shape == (90, M, 4), "float data of 90 x %d x 4 words" % M)
    xyz = words[:, :, :3].astype(float)
    check(np.all(words[40, :, 3] == -1), "frame 40's residuals are -1 (invalid)")
    check(np.all(words[np.arange(90) != 40, :, 3] >= 0), "other residuals are >= 0")
    valid = np.arange(90) != 40
    diff = np.max(np.abs(xyz[valid] - trc_mm[valid]))
    print("max |C3D - TRC| = %.3g mm" % diff)
    check(diff < 1e-3, "C3D points equal the TRC's within float precision (got %.3g mm)" % diff)

    # ROTATION group (C-Motion's segment poses, the layout ezc3d reads): after
    # the point data, per frame and segment a 4x4 matrix column by column and
    # a residual; each equals the record's segment centre (mm) and rotation.
    segments = list(records[0]["segments"])
    S = len(segments)
    check(p["ROTATION:USED"][0] == [S], "ROTATION:USED = %d segments" % S)
    check(p["ROTATION:FRAMES"][0] == [90] and p["ROTATION:RATIO"][0] == [1], "ROTATION:FRAMES, RATIO")
    check(abs(p["ROTATION:RATE"][0][0] - 30) < 1e-6, "ROTATION:RATE")
    check(sorted(p["ROTATION:LABELS"][0]) == sorted(segments), "ROTATION:LABELS are the model's segments")
    point_blocks = -(-90 * M * 16 // 512)
    rot_start = p["ROTATION:DATA_START"][0][0]
    check(rot_start == header["data_start"] + point_blocks, "ROTATION:DATA_START is the block after the point data")
    with open(os.path.join(a.work, "walk.c3d"), "rb") as f:
        raw_bytes = f.read()
    check(len(raw_bytes) == (rot_start - 1 + -(-90 * S * 68 // 512)) * 512, "the file ends with the rotation blocks")
    rot = np.frombuffer(raw_bytes, dtype="<f4", count=90 * S * 17, offset=(rot_start - 1) * 512).reshape(90, S, 17)
    check(np.all(rot[40, :, 16] == -1) and np.all(rot[40, :, :16] == 0), "frame 40's rotations are invalid (residual -1)")
    worst_t = worst_r = 0.0
    for f in (k for k in range(90) if k != 40):
        for k, label in enumerate(p["ROTATION:LABELS"][0]):
            m = rot[f, k, :16].astype(float).reshape(4, 4).T  # column by column
            seg = records[f]["segments"][label]
            worst_t = max(worst_t, np.max(np.abs(m[:3, 3] - 1000 * np.array(seg["center"]))))
            worst_r = max(worst_r, np.max(np.abs(m[:3, :3] - np.array(seg["rotation"]).reshape(3, 3))))
            check(np.allclose(m[3], [0, 0, 0, 1]) and rot[f, k, 16] == 0, "frame %d %s: last row 0 0 0 1" % (f, label))
    print("ROTATION vs the records: max |t - centre| %.3g mm, max |R - rotation| %.3g" % (worst_t, worst_r))
    check(worst_t < 1e-3 and worst_r < 1e-6, "ROTATION matrices are the segments' poses within float precision")

    # With --lowpass the ROTATION group is filtered as the poses format filters
    # segments: each matrix equals the low-passed poses' segment.
    _, _, p_low, _ = read_c3d(export("c3d", "low.c3d", "--units", "mm", "--lowpass", str(cutoff)))
    low_poses = [json.loads(l) for l in open(export("poses", "low2.jsonl", "--lowpass", str(cutoff)))]
    with open(os.path.join(a.work, "low.c3d"), "rb") as f:
        low_bytes = f.read()
    low_start = p_low["ROTATION:DATA_START"][0][0]
    rot_low = np.frombuffer(low_bytes, dtype="<f4", count=90 * S * 17, offset=(low_start - 1) * 512).reshape(90, S, 17)
    check(np.all(rot_low[40, :, 16] == -1), "--lowpass: frame 40's rotations stay invalid")
    worst_t = worst_r = moved = 0.0
    for f in (k for k in range(90) if k != 40):
        for k, label in enumerate(p_low["ROTATION:LABELS"][0]):
            m = rot_low[f, k, :16].astype(float).reshape(4, 4).T
            seg = low_poses[f]["segments"][label]
            worst_t = max(worst_t, np.max(np.abs(m[:3, 3] - 1000 * np.array(seg["center"]))))
            worst_r = max(worst_r, np.max(np.abs(m[:3, :3] - np.array(seg["rotation"]).reshape(3, 3))))
            moved = max(moved, np.max(np.abs(m[:3, :3] - np.array(records[f]["segments"][label]["rotation"]).reshape(3, 3))))
    print("--lowpass ROTATION vs the low-passed poses: max |t - centre| %.3g mm, max |R - rotation| %.3g; "
          "max change from the fit %.3g" % (worst_t, worst_r, moved))
    check(worst_t < 1e-3 and worst_r < 1e-6, "--lowpass ROTATION matrices are the low-passed poses' segments")
    check(moved > 1e-3, "--lowpass filters the ROTATION matrices (they differ from the fit's)")

    if failures:
        sys.exit("%d checks failed" % len(failures))
    print("all checks passed")


if __name__ == "__main__":
    main()
