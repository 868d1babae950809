#!/usr/bin/python3
"""Derive the built-in body models (models/hand.yaml, body.yaml, body19.yaml) from
the MakeHuman neutral adult mesh and skeleton (CC0), reproducibly.

    /usr/bin/python3 scripts/derive_models.py              # print the measurements
    /usr/bin/python3 scripts/derive_models.py --write models  # (re)write the YAML files
    /usr/bin/python3 scripts/derive_models.py --check models  # exit 1 if they differ

Inputs (data/mesh/makehuman by default, --data to change):
  base.obj          19158 vertices in decimetres, Y up, character facing +Z, its
                    right side at -X; group `body` is the skin; each `joint-*` group
                    is a small cube whose centroid is a joint centre.
  default_weights.mhw  skinning weights; a skin vertex belongs to the bone that
                    weighs it most.
How each number is measured is written beside it below and in docs/model-format.md
("Where the built-in dimensions come from").
"""

import argparse
import collections
import json
import os
import sys

import numpy as np

DM = 0.1  # decimetres → metres
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DATA = os.path.normpath(os.path.join(HERE, "..", "data", "mesh", "makehuman"))


# --- reading MakeHuman --------------------------------------------------------

class MakeHuman:
    def __init__(self, data_dir):
        vertices, groups, group = [], collections.defaultdict(set), None
        with open(os.path.join(data_dir, "base.obj")) as f:
            for line in f:
                if line.startswith("v "):
                    vertices.append([float(x) for x in line.split()[1:4]])
                elif line.startswith("g "):
                    group = line.split()[1]
                elif line.startswith("f "):
                    for token in line.split()[1:]:
                        groups[group].add(int(token.split("/")[0]) - 1)
        self.v = np.array(vertices)  # decimetres
        self.groups = groups
        with open(os.path.join(data_dir, "default_weights.mhw")) as f:
            weights = json.load(f)["weights"]
        best = {}
        for bone, pairs in weights.items():
            for vertex, w in pairs:
                if vertex not in best or w > best[vertex][1]:
                    best[vertex] = (bone, w)
        skin = sorted(groups["body"])
        self.skin = np.array(skin)
        self.skin_bone = np.array([best.get(v, ("", 0))[0] for v in skin])

    def joint(self, name):
        """Centre of a joint-<name> cube (decimetres)."""
        members = self.groups.get("joint-" + name)
        if not members:
            sys.exit("derive_models: base.obj has no group joint-" + name)
        return self.v[sorted(members)].mean(axis=0)

    def skin_of(self, bones):
        """Skin vertices whose heaviest bone is one of `bones` (decimetres)."""
        mask = np.isin(self.skin_bone, list(bones))
        return self.v[self.skin[mask]]


def radial_radius(points, a, b, t_lo=0.2, t_hi=0.8):
    """Median distance of `points` from the line a→b, over those whose projection
    falls in [t_lo, t_hi] of the way (away from the joint bulges at both ends)."""
    d = b - a
    length = np.linalg.norm(d)
    u = d / length
    t = (points - a) @ u / length
    keep = (t >= t_lo) & (t <= t_hi)
    rel = points[keep] - a
    radial = rel - np.outer(rel @ u, u)
    r = np.linalg.norm(radial, axis=1)
    return float(np.median(r)), int(keep.sum())


def slice_extents(points, along, start, stop, step, across, min_points=6):
    """Cut `points` into slabs of thickness `step` along coordinate `along` from
    `start` to `stop`; in every slab with at least `min_points` points take half
    the extent and the mid-point of each coordinate in `across`. Returns the mean
    half extents (plus the slab count) and the mean mid-points."""
    halves, mids = [], []
    for a in np.arange(start, stop - 1e-12, step):
        s = points[(points[:, along] >= a) & (points[:, along] < a + step)]
        if len(s) >= min_points:
            lo, hi = s[:, across].min(axis=0), s[:, across].max(axis=0)
            halves.append((hi - lo) / 2)
            mids.append((hi + lo) / 2)
    h, m = np.mean(halves, axis=0), np.mean(mids, axis=0)
    return [float(h[0]), float(h[1]), len(halves)], [float(m[0]), float(m[1])]


def unit(v):
    return v / np.linalg.norm(v)


def rotation_between(a, b):
    """The smallest rotation taking unit vector a to unit vector b."""
    v = np.cross(a, b)
    c = float(a @ b)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


def r4(x):
    """Round to 0.1 mm (metres, 4 decimals)."""
    return float(np.round(x, 4))


# --- the hand -----------------------------------------------------------------

FINGERS = ["index", "middle", "ring", "little"]  # MakeHuman finger2 .. finger5


def derive_hand(mh):
    """Right hand (MakeHuman .R: the character's right is -X). Hand frame:
    origin at the palm centre, +y from the wrist joint to the middle-finger MCP,
    +x toward the thumb side (little MCP → index MCP, made ⟂ y), +z = x × y, the
    palmar side (the rest-pose fingers flex toward +z). Metres."""
    wrist = mh.joint("r-hand")
    mcp = {f: mh.joint("r-finger-%d-1" % f) for f in range(1, 6)}
    y = unit(mcp[3] - wrist)
    x = mcp[2] - mcp[5]
    x = unit(x - (x @ y) * y)
    z = np.cross(x, y)
    R = np.array([x, y, z])

    def H(p):  # MakeHuman decimetres → hand frame metres, origin at the wrist joint
        return R @ (np.asarray(p) - wrist) * DM

    def Hs(points):
        return (points - wrist) @ R.T * DM

    out = {"frame": R}
    # Palm: elliptic cylinder along y from the wrist joint to the mean MCP height of
    # the four fingers; radii = mean over 5 mm slices of half the x and z extent of
    # the palm skin (bones wrist, metacarpal1-4); centred on the mean of the slices'
    # mid-points.
    mcp_h = {f: H(mcp[f]) for f in range(2, 6)}
    L = float(np.mean([mcp_h[f][1] for f in range(2, 6)]))
    palm = Hs(mh.skin_of(["wrist.R"] + ["metacarpal%d.R" % k for k in range(1, 5)]))
    half, mid = slice_extents(palm, 1, 0.0, L, 0.005, (0, 2))
    centre = np.array([mid[0], L / 2, mid[1]])
    out["palm"] = dict(length=r4(L), radii=[r4(half[0]), r4(half[1])], slices=half[2])
    out["wrist"] = [r4(c) for c in -centre]

    def P(p):  # MakeHuman → palm frame (origin at the palm centre)
        return H(p) - centre

    # Fingers: straightened along +y from their MCP; segment length = distance of
    # consecutive joint centres (MCP, PIP, DIP, tip); radius = median skin distance
    # from that bone's axis (radial_radius).
    for k, f in enumerate(FINGERS, start=2):
        js = [mh.joint("r-finger-%d-%d" % (k, n)) for n in range(1, 5)]
        segs = []
        for n in range(3):
            r, count = radial_radius(mh.skin_of(["finger%d-%d.R" % (k, n + 1)]), js[n], js[n + 1])
            segs.append(dict(length=r4(np.linalg.norm(js[n + 1] - js[n]) * DM), radius=r4(r * DM), samples=count))
        out[f] = dict(mcp=[r4(c) for c in P(js[0])], segments=segs)

    # Thumb: CMC, MCP, IP, tip = finger-1-1..4. An axis-aligned cylinder cannot
    # follow the diagonal MakeHuman thumb, so the rest thumb points along +x
    # (abducted in the palm plane, clear of the index finger) from the MakeHuman CMC.
    # Its MCP/IP flexion axis is MakeHuman's: the mean bend axis d1 × d2 of the
    # thumb's bones, carried by the smallest rotation that takes the metacarpal's
    # direction onto +x.
    js = [mh.joint("r-finger-1-%d" % n) for n in range(1, 5)]
    segs = []
    for n in range(3):
        r, count = radial_radius(mh.skin_of(["finger1-%d.R" % (n + 1)]), js[n], js[n + 1])
        segs.append(dict(length=r4(np.linalg.norm(js[n + 1] - js[n]) * DM), radius=r4(r * DM), samples=count))
    d = [unit(R @ (js[n + 1] - js[n])) for n in range(3)]
    bend = unit(unit(np.cross(d[0], d[1])) + unit(np.cross(d[1], d[2])))
    bend = unit(bend - (bend @ d[0]) * d[0])
    axis = rotation_between(d[0], np.array([1.0, 0, 0])) @ bend
    axis[0] = 0.0  # ⟂ the rest thumb (+x), to the rounding of the line above
    axis = unit(np.round(unit(axis), 3))
    out["thumb"] = dict(cmc=[r4(c) for c in P(js[0])], segments=segs, flexion_axis=[float(np.round(a, 4)) for a in axis],
                        makehuman_direction=[float(np.round(c, 3)) for c in d[0]])
    out["hand_length"] = r4(np.linalg.norm(H(mh.joint("r-finger-3-4"))))  # wrist joint → middle fingertip
    return out


def fmt(x):
    s = "%.5f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(v):
    return "[" + ", ".join(fmt(c) for c in v) + "]"


HEADER = """\
# Generated by scripts/derive_models.py from the MakeHuman neutral adult (CC0):
#   /usr/bin/python3 scripts/derive_models.py --write models
# Edit the script and regenerate rather than editing the numbers here; the format
# is documented in docs/model-format.md.
"""


def hand_yaml(h):
    L = h["palm"]["length"]
    lines = [HEADER, "kcgmm_model: 1", "name: hand",
             'description: >-\n  Right adult hand, 16 segments, 15 joints, 27 DOF (Cheng & Trivedi). Hand frame:\n'
             '  fingers along +y, thumb side +x, palmar side +z (positive flexion curls toward +z).\n'
             '  Rest pose: fingers straight and together, thumb abducted along +x in the palm plane.',
             "units: metres", "root: palm", "root_center: [0, 0, 0]",
             "defaults: {sigma_position: 0.001, sigma_axis: 0.02}", "", "segments:",
             "  # palm: solid elliptic cylinder along y (radii across x = half width, z = half thickness)",
             "  - {name: palm, shape: {type: cylinder, axis: y, length: %s, radii: %s}}" % (fmt(L), vec(h["palm"]["radii"]))]
    thumb_names = ["thumb_metacarpal", "thumb_proximal", "thumb_distal"]
    finger_parts = ["proximal", "middle", "distal"]
    for n, s in zip(thumb_names, h["thumb"]["segments"]):
        lines.append("  - {name: %s, shape: {type: cylinder, axis: x, length: %s, radius: %s}}" % (n, fmt(s["length"]), fmt(s["radius"])))
    for f in FINGERS:
        for p, s in zip(finger_parts, h[f]["segments"]):
            lines.append("  - {name: %s_%s, shape: {type: cylinder, axis: y, length: %s, radius: %s}}" % (f, p, fmt(s["length"]), fmt(s["radius"])))

    lines += ["", "joints:",
              "  # Thumb. CMC: spherical, angles (x, y, z) about the palm's axes, R_rel = Rz Ry Rx:",
              "  # x twists the thumb about its own axis, y < 0 lifts it palmar (toward +z),",
              "  # z > 0 swings it toward the fingers (adduction). MCP and IP flex about one axis",
              "  # (MakeHuman's thumb bend axis); positive flexion curls the tip toward the palm."]
    ts = h["thumb"]["segments"]
    lines.append("  - {name: thumb_cmc, type: spherical, head: palm, tail: thumb_metacarpal,")
    lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(h["thumb"]["cmc"]), vec([-ts[0]["length"] / 2, 0, 0])))
    lines.append("     range_deg: [[-30, 45], [-70, 20], [-15, 70]]}")
    ax = vec(h["thumb"]["flexion_axis"])
    for name, head, tail, a, b, rng in [("thumb_mcp", "thumb_metacarpal", "thumb_proximal", ts[0], ts[1], "[[-10, 60]]"),
                                        ("thumb_ip", "thumb_proximal", "thumb_distal", ts[1], ts[2], "[[-15, 80]]")]:
        lines.append("  - {name: %s, type: revolute, head: %s, tail: %s," % (name, head, tail))
        lines.append("     head_anchor: %s, tail_anchor: %s," % (vec([a["length"] / 2, 0, 0]), vec([-b["length"] / 2, 0, 0])))
        lines.append("     axis: %s, range_deg: %s}" % (ax, rng))
    lines += ["  # Fingers. MCP: Hardy-Spicer, flexion about the palm's x (q_ij), then abduction",
              "  # about the proximal phalanx's own z (q_ji; positive toward the little finger).",
              "  # PIP and DIP: revolute about x. Positive flexion curls toward the palm (+z)."]
    abd = {"index": 20, "middle": 15, "ring": 15, "little": 25}
    for f in FINGERS:
        s = h[f]["segments"]
        lines.append("  - {name: %s_mcp, type: hardy_spicer, head: palm, tail: %s_proximal," % (f, f))
        lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(h[f]["mcp"]), vec([0, -s[0]["length"] / 2, 0])))
        lines.append("     axes: [[1, 0, 0], [0, 0, 1]], range_deg: [[-20, 90], [-%d, %d]]}" % (abd[f], abd[f]))
        for name, head, tail, a, b, rng in [("pip", "proximal", "middle", s[0], s[1], "[[0, 110]]"),
                                            ("dip", "middle", "distal", s[1], s[2], "[[-5, 80]]")]:
            lines.append("  - {name: %s_%s, type: revolute, head: %s_%s, tail: %s_%s," % (f, name, f, head, f, tail))
            lines.append("     head_anchor: %s, tail_anchor: %s," % (vec([0, a["length"] / 2, 0]), vec([0, -b["length"] / 2, 0])))
            lines.append("     axis: [1, 0, 0], range_deg: %s}" % rng)

    lines += ["", "sites:", "  - {name: wrist, segment: palm, offset: %s}" % vec(h["wrist"]),
              "  - {name: thumb_tip, segment: thumb_distal, offset: %s}" % vec([ts[2]["length"] / 2, 0, 0])]
    for f in FINGERS:
        lines.append("  - {name: %s_tip, segment: %s_distal, offset: %s}" % (f, f, vec([0, h[f]["segments"][2]["length"] / 2, 0])))
    return "\n".join(lines) + "\n"


# --- the body -----------------------------------------------------------------

TORSO_BONES = ["root", "spine01", "spine02", "spine03", "spine04", "spine05", "pelvis.L", "pelvis.R", "breast.L",
               "breast.R", "clavicle.L", "clavicle.R"]
PELVIS_BONES = ["spine05", "pelvis.L", "pelvis.R"]
HEAD_PREFIXES = ("head", "jaw", "neck", "levator", "oris", "special", "temporalis", "risorius", "oculi",
                 "orbicularis", "eye", "tongue")


def derive_body(mh):
    """World frame Z up, metres: (x, y, z)_world = (x, -z, y)_MakeHuman / 10, so
    the body faces -y and its right side is -x. Everything is measured on the right
    side (MakeHuman is mirror-symmetric) and mirrored to the left."""

    def W(p):
        p = np.asarray(p, dtype=float)
        return np.array([p[..., 0], -p[..., 2], p[..., 1]]).T * DM

    out = {}
    j = {n: W(mh.joint(n)) for n in ["r-upper-leg", "r-knee", "r-ankle", "r-shoulder", "r-elbow", "r-hand",
                                     "neck", "head", "head-2", "ground"]}
    # Limbs: length = distance of joint centres; radius = median skin distance from
    # the bone axis (radial_radius) over the limb's two MakeHuman bones.
    def limb(bones, a, b):
        r, count = radial_radius(mh.skin_of(bones), mh.joint(a), mh.joint(b))
        return dict(length=r4(np.linalg.norm(j[b] - j[a])), radius=r4(r * DM), samples=count)
    out["upper_arm"] = limb(["upperarm01.R", "upperarm02.R"], "r-shoulder", "r-elbow")
    out["lower_arm"] = limb(["lowerarm01.R", "lowerarm02.R"], "r-elbow", "r-hand")
    out["thigh"] = limb(["upperleg01.R", "upperleg02.R"], "r-upper-leg", "r-knee")
    out["shin"] = limb(["lowerleg01.R", "lowerleg02.R"], "r-knee", "r-ankle")

    # Heights. The legs hang straight down from the hip joints (MakeHuman's stand
    # apart); the ankles are kept at MakeHuman's ankle height above its ground.
    ankle_z = j["r-ankle"][2] - j["ground"][2]
    hip_z = ankle_z + out["shin"]["length"] + out["thigh"]["length"]
    lift = hip_z - j["r-upper-leg"][2]  # MakeHuman z → model z above the hips
    out["ankle_height"] = r4(ankle_z)
    out["hip"] = [r4(j["r-upper-leg"][0]), r4(j["r-upper-leg"][1]), r4(hip_z)]
    out["shoulder"] = [r4(j["r-shoulder"][0]), r4(j["r-shoulder"][1]), r4(j["r-shoulder"][2] + lift)]
    neck = np.array([0.0, j["neck"][1], j["neck"][2] + lift])

    # Torso: elliptic cylinder along z from hip-joint height to the neck joint (the
    # base of the neck); radii = mean over 2.5 cm slices of half the x and y extent
    # of the torso skin (bones spine*, root, pelvis, breast, clavicle); its axis at
    # x = 0 and at the mean of the slices' y mid-points.
    torso = W(mh.skin_of(TORSO_BONES))
    torso[:, 2] += lift
    half, mid = slice_extents(torso, 2, hip_z, neck[2], 0.025, (0, 1), min_points=8)
    out["torso"] = dict(length=r4(neck[2] - hip_z), radii=[r4(half[0]), r4(half[1])],
                        center=[0.0, r4(mid[1]), r4((neck[2] + hip_z) / 2)], slices=half[2])
    out["neck"] = [r4(c) for c in neck]

    # Pelvis: ellipsoid spanning the skin of the pelvis bones (spine05, pelvis.L,
    # pelvis.R: from the crotch to a little above the hip joints, as wide as the
    # hips); semi-axes = half its extent, centre at the middle of the extent. The
    # torso's Gaussian falls off toward its lower end and the thighs' toward their
    # upper ends, which left the hips' voxels to whatever came near (measured: the
    # hands folded into them; docs/measurements.md, Results).
    pelvis = W(mh.skin_of(PELVIS_BONES))
    pelvis[:, 2] += lift
    lo, hi = pelvis.min(axis=0), pelvis.max(axis=0)
    out["pelvis"] = dict(semi_axes=[r4((hi[0] - lo[0]) / 2), r4((hi[1] - lo[1]) / 2), r4((hi[2] - lo[2]) / 2)],
                         center=[0.0, r4((hi[1] + lo[1]) / 2), r4((hi[2] + lo[2]) / 2)])

    # Head (with the neck): ellipsoid from the neck joint to the top of the skin;
    # x and y semi-axes = half the extent of the head skin above the neck joint, its
    # centre over the middle of that extent.
    head = W(mh.skin_of([b for b in set(mh.skin_bone) if b.startswith(HEAD_PREFIXES)]))
    head[:, 2] += lift
    head = head[head[:, 2] >= neck[2]]
    top = head[:, 2].max()
    lo, hi = head.min(axis=0), head.max(axis=0)
    out["head"] = dict(semi_axes=[r4((hi[0] - lo[0]) / 2), r4((hi[1] - lo[1]) / 2), r4((top - neck[2]) / 2)],
                       center=[0.0, r4((hi[1] + lo[1]) / 2), r4((top + neck[2]) / 2)])
    out["height"] = r4(top)  # the model's top of head above z = 0
    out["makehuman_height"] = r4(W(mh.v[mh.skin])[:, 2].max() - W(mh.v[mh.skin])[:, 2].min())
    return out


HAND_SEMI_AXES = [0.025, 0.045, 0.085]   # m: thickness (x), width (y: palm toward the thigh), length (z)
FOOT_SEMI_AXES = [0.045, 0.12, 0.035]    # m: width (x), length (y), height (z)
FOOT_ANKLE_ANCHOR = [0, 0.06, 0.035]     # the ankle joint in the foot's frame: above, toward the heel


def body_yaml(b, name):
    """name 'body' (spherical neck, lumbar, shoulders, hips, wrists, ankles; hands,
    feet and a pelvis: 40 DOF), 'body14' (the same without the pelvis: the default
    body until 2026-12-23, 37 DOF) or 'body19' (revolute neck, Hardy-Spicer
    shoulders and hips: the paper's 19 DOF)."""
    full = name != "body19"  # spherical joints, hands and feet
    pelvis = name == "body"
    t = b["torso"]
    tc = np.array(t["center"])
    hc = np.array(b["head"]["center"])
    rel = lambda p: [r4(c) for c in np.asarray(p) - tc]
    if full and not pelvis:
        desc = ("Adult human body without a pelvis (the default body until 2026-12-23), 14 segments,\n"
                "  13 joints, 37 DOF: spherical neck, shoulders, hips, wrists and ankles, revolute elbows and\n"
                "  knees. World Z up, facing -y, the body's right at -x.\n"
                "  Rest pose: standing, arms hanging along the body, ankles at their height above z = 0.")
    elif full:
        desc = ("Adult human body, 15 segments, 14 joints, 40 DOF: spherical neck, lumbar, shoulders, hips,\n"
                "  wrists and ankles, revolute elbows and knees. World Z up, facing -y, the body's right at -x.\n"
                "  Rest pose: standing, arms hanging along the body, ankles at their height above z = 0.")
    else:
        desc = ("Adult human body, 10 segments, 9 joints, the paper's 19 DOF: revolute neck,\n"
                "  Hardy-Spicer shoulders and hips, revolute elbows and knees. World Z up, facing -y,\n"
                "  the body's right at -x. Rest pose: standing, arms hanging, ankles above z = 0.")
    lines = [HEADER, "kcgmm_model: 1", "name: %s" % name, "description: >-\n  " + desc, "units: metres",
             "root: torso", "root_center: %s" % vec(tc), "defaults: {sigma_position: 0.001, sigma_axis: 0.02}", "",
             "segments:",
             "  - {name: torso, shape: {type: cylinder, axis: z, length: %s, radii: %s}}" % (fmt(t["length"]), vec(t["radii"])),
             "  - {name: head, shape: {type: ellipsoid, semi_axes: %s}}" % vec(b["head"]["semi_axes"])]
    for side in ["left", "right"]:
        for part in ["upper_arm", "lower_arm", "thigh", "shin"]:
            lines.append("  - {name: %s_%s, shape: {type: cylinder, axis: z, length: %s, radius: %s}}"
                         % (side, part, fmt(b[part]["length"]), fmt(b[part]["radius"])))
    if full:
        # Hands and feet, sized by hand the way a user would measure them on the
        # MakeHuman adult (hand 17 cm from the wrist joint, 9 cm wide, 5 cm thick;
        # foot 24 cm long, 9 cm wide, 7 cm high). Without them the voxels of the
        # hands and feet pull the forearms and shins past the wrists and ankles
        # (measured: the whole lower body 10 cm low on the capture sample).
        for side in ["left", "right"]:
            lines.append("  - {name: %s_hand, shape: {type: ellipsoid, semi_axes: %s}}" % (side, vec(HAND_SEMI_AXES)))
        for side in ["left", "right"]:
            lines.append("  - {name: %s_foot, shape: {type: ellipsoid, semi_axes: %s}}" % (side, vec(FOOT_SEMI_AXES)))
        if pelvis:
            lines.append("  - {name: hips, shape: {type: ellipsoid, semi_axes: %s}}" % vec(b["pelvis"]["semi_axes"]))
    neck = np.array(b["neck"])
    lines += ["", "joints:"]
    if full:
        lines += ["  # Spherical joints: angles (x, y, z) about the torso's axes, R_rel = Rz Ry Rx.",
                  "  # x > 0 swings a hanging limb backward (+y) and bows the head forward (-y);",
                  "  # y > 0 swings a limb toward -x (outward on the right, inward on the left);",
                  "  # z twists a segment about its own long axis."]
        lines.append("  - {name: neck, type: spherical, head: torso, tail: head,")
        lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(rel(neck)), vec([r4(c) for c in neck - hc])))
        lines.append("     range_deg: [[-50, 60], [-40, 40], [-70, 70]]}")
    else:
        lines += ["  # Neck: revolute about x (nodding; positive bows the head forward, toward -y)."]
        lines.append("  - {name: neck, type: revolute, head: torso, tail: head,")
        lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(rel(neck)), vec([r4(c) for c in neck - hc])))
        lines.append("     axis: [1, 0, 0], range_deg: [[-60, 50]]}")
        lines += ["  # Shoulders and hips: Hardy-Spicer, flexion about the torso's -x (q_ij; positive",
                  "  # swings the limb forward, toward -y), then abduction about the limb's own y",
                  "  # (q_ji; the sign is chosen per side so that positive is outward)."]
    for side, sx in [("left", -1.0), ("right", 1.0)]:
        sh = np.array(b["shoulder"]) * [sx, 1, 1]
        hp = np.array(b["hip"]) * [sx, 1, 1]
        ua, la, th, sn = (b[p]["length"] for p in ["upper_arm", "lower_arm", "thigh", "shin"])
        out_y = 1 if side == "right" else -1  # +y rotation swings a hanging limb toward -x (the right side)
        for joint, seg, p, length, sph_range, hs_range in [
                ("shoulder", "upper_arm", sh, ua, "[[-170, 60], [%s], [-90, 90]]", "[[-60, 170], [-30, 170]]"),
                ("hip", "thigh", hp, th, "[[-120, 30], [%s], [-45, 45]]", "[[-30, 120], [-30, 45]]")]:
            abduction = ("-30, 90" if joint == "shoulder" else "-30, 45") if side == "right" else \
                        ("-90, 30" if joint == "shoulder" else "-45, 30")
            lines.append("  - {name: %s_%s, type: %s, head: torso, tail: %s_%s,"
                         % (side, joint, "spherical" if full else "hardy_spicer", side, seg))
            lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(rel(p)), vec([0, 0, length / 2])))
            if full:
                lines.append("     range_deg: %s}" % (sph_range % abduction))
            else:
                lines.append("     axes: [[-1, 0, 0], [0, %d, 0]], range_deg: %s}" % (out_y, hs_range))
        for joint, head, tail, a, bl, axis, rng in [
                ("elbow", "upper_arm", "lower_arm", ua, la, "[-1, 0, 0]", "[[0, 150]]"),
                ("knee", "thigh", "shin", th, sn, "[1, 0, 0]", "[[0, 150]]")]:
            lines.append("  - {name: %s_%s, type: revolute, head: %s_%s, tail: %s_%s,"
                         % (side, joint, side, head, side, tail))
            lines.append("     head_anchor: %s, tail_anchor: %s," % (vec([0, 0, -a / 2]), vec([0, 0, bl / 2])))
            lines.append("     axis: %s, range_deg: %s}  # positive flexes (%s)"
                         % (axis, rng, "hand forward" if joint == "elbow" else "foot backward"))
        if full:
            # Wrist: the hand hangs along the forearm; ankle: the foot's centre ahead
            # (-y) of and below the ankle joint. x flexes, y abducts, z twists.
            lines.append("  - {name: %s_wrist, type: spherical, head: %s_lower_arm, tail: %s_hand," % (side, side, side))
            lines.append("     head_anchor: %s, tail_anchor: %s," % (vec([0, 0, -la / 2]), vec([0, 0, HAND_SEMI_AXES[2]])))
            lines.append("     range_deg: [[-80, 80], [-40, 40], [-90, 90]]}")
            lines.append("  - {name: %s_ankle, type: spherical, head: %s_shin, tail: %s_foot," % (side, side, side))
            lines.append("     head_anchor: %s, tail_anchor: %s," % (vec([0, 0, -sn / 2]), vec(FOOT_ANKLE_ANCHOR)))
            lines.append("     range_deg: [[-50, 40], [-30, 30], [-30, 30]]}")
    hips = (np.array(b["hip"]) * [-1, 1, 1] + np.array(b["hip"])) / 2
    if pelvis:
        # The pelvis hangs from the torso at the hips' midpoint, with a little play
        # (the torso is one rigid segment from the hips to the neck).
        lines.append("  - {name: lumbar, type: spherical, head: torso, tail: hips,")
        lines.append("     head_anchor: %s, tail_anchor: %s," % (vec(rel(hips)), vec([r4(c) for c in hips - np.array(b["pelvis"]["center"])])))
        lines.append("     range_deg: [[-20, 20], [-20, 20], [-20, 20]]}")
    lines += ["", "sites:",
              "  - {name: pelvis, segment: torso, offset: %s}  # midpoint of the hip joints" % vec(rel(hips)),
              "  - {name: thorax, segment: torso, offset: %s}  # base of the neck (the neck joint)" % vec(rel(neck)),
              "  - {name: head, segment: head, offset: %s}  # top of the head" % vec([0, 0, b["head"]["semi_axes"][2]])]
    if not full:  # in 'body' the wrists and ankles are joints
        for side in ["left", "right"]:
            lines.append("  - {name: %s_wrist, segment: %s_lower_arm, offset: %s}" % (side, side, vec([0, 0, -b["lower_arm"]["length"] / 2])))
        for side in ["left", "right"]:
            lines.append("  - {name: %s_ankle, segment: %s_shin, offset: %s}" % (side, side, vec([0, 0, -b["shin"]["length"] / 2])))
    return "\n".join(lines) + "\n"


# --- report -------------------------------------------------------------------

def report(h, b):
    mm = lambda x: "%.1f" % (x * 1000)
    cm = lambda x: "%.1f" % (x * 100)
    print("HAND (right, mm; lengths between joint centres, radius = median skin distance from the bone)")
    print("  hand length (wrist joint → middle fingertip) %s" % mm(h["hand_length"]))
    print("  palm: length %s, half width %s, half thickness %s (%d slices)"
          % (mm(h["palm"]["length"]), mm(h["palm"]["radii"][0]), mm(h["palm"]["radii"][1]), h["palm"]["slices"]))
    print("  %-7s %-26s %-26s %-26s %s" % ("", "metacarpal/proximal", "proximal/middle", "distal", "base joint (palm frame)"))
    for f in ["thumb"] + FINGERS:
        s = h[f]["segments"]
        base = h[f]["cmc"] if f == "thumb" else h[f]["mcp"]
        print("  %-7s " % f + " ".join("L %5s r %4s (n=%3d)     " % (mm(x["length"]), mm(x["radius"]), x["samples"]) for x in s)
              + "[%s]" % ", ".join(mm(c) for c in base))
    print("  thumb flexion axis (rest thumb along +x): %s; MakeHuman metacarpal direction in the hand frame: %s"
          % (h["thumb"]["flexion_axis"], h["thumb"]["makehuman_direction"]))
    print()
    print("BODY (cm; world Z up)")
    print("  height (ground to top of head) %s; MakeHuman skin height %s; ankle height %s"
          % (cm(b["height"]), cm(b["makehuman_height"]), cm(b["ankle_height"])))
    t = b["torso"]
    print("  torso: length %s, half width %s, half depth %s (%d slices), centre %s"
          % (cm(t["length"]), cm(t["radii"][0]), cm(t["radii"][1]), t["slices"], [cm(c) for c in t["center"]]))
    print("  head: semi-axes %s, centre %s" % ([cm(c) for c in b["head"]["semi_axes"]], [cm(c) for c in b["head"]["center"]]))
    print("  pelvis (segment hips): semi-axes %s, centre %s" % ([cm(c) for c in b["pelvis"]["semi_axes"]],
                                                            [cm(c) for c in b["pelvis"]["center"]]))
    for p in ["upper_arm", "lower_arm", "thigh", "shin"]:
        print("  %-9s length %s radius %s (n=%d)" % (p, cm(b[p]["length"]), cm(b[p]["radius"]), b[p]["samples"]))
    print("  right shoulder %s, right hip %s, neck %s" % ([cm(c) for c in b["shoulder"]], [cm(c) for c in b["hip"]],
                                                          [cm(c) for c in b["neck"]]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default=DEFAULT_DATA, help="MakeHuman folder (default: %(default)s)")
    ap.add_argument("--write", metavar="DIR", help="write hand.yaml, body.yaml, body14.yaml, body19.yaml into DIR")
    ap.add_argument("--check", metavar="DIR", help="exit 1 when the files in DIR differ from what would be written")
    args = ap.parse_args()
    mh = MakeHuman(args.data)
    h, b = derive_hand(mh), derive_body(mh)
    files = {"hand.yaml": hand_yaml(h), "body.yaml": body_yaml(b, "body"), "body14.yaml": body_yaml(b, "body14"), "body19.yaml": body_yaml(b, "body19")}
    if args.check:
        stale = [n for n, text in files.items()
                 if not os.path.exists(os.path.join(args.check, n)) or open(os.path.join(args.check, n)).read() != text]
        if stale:
            print("derive_models: out of date: " + ", ".join(stale))
            return 1
        print("derive_models: %s up to date" % ", ".join(files))
        return 0
    report(h, b)
    if args.write:
        for n, text in files.items():
            with open(os.path.join(args.write, n), "w") as f:
                f.write(text)
            print("wrote " + os.path.join(args.write, n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
