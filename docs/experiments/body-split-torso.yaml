# An experiment, not a built-in model (docs/measurements.md, "A torso in two parts"):
# models/body.yaml with its torso split into a 30 cm chest (`torso`, the root) and a
# 24 cm `abdomen`, joined by a spherical `thoracic` joint. Named `body` so that
#   KCGMM_MODEL_DIR=DIR kcgmm track --model body ...
# with this file copied to DIR/body.yaml tracks with it. The range below is the
# second try (+-10 deg); the first was [[-30, 30], [-20, 20], [-30, 30]].

kcgmm_model: 1
name: body
description: >-
  Adult human body, 15 segments, 14 joints, 40 DOF: spherical neck, lumbar, shoulders, hips,
  wrists and ankles, revolute elbows and knees. World Z up, facing -y, the body's right at -x.
  Rest pose: standing, arms hanging along the body, ankles at their height above z = 0.
units: metres
root: torso
root_center: [0, -0.0441, 1.2668]
defaults: {sigma_position: 0.001, sigma_axis: 0.02}

segments:
  - {name: torso, shape: {type: cylinder, axis: z, length: 0.3002, radii: [0.1397, 0.0923]}}
  - {name: abdomen, shape: {type: cylinder, axis: z, length: 0.2402, radii: [0.1397, 0.0923]}}
  - {name: head, shape: {type: ellipsoid, semi_axes: [0.0879, 0.1036, 0.1301]}}
  - {name: left_upper_arm, shape: {type: cylinder, axis: z, length: 0.2276, radius: 0.0427}}
  - {name: left_lower_arm, shape: {type: cylinder, axis: z, length: 0.2263, radius: 0.0293}}
  - {name: left_thigh, shape: {type: cylinder, axis: z, length: 0.4213, radius: 0.0789}}
  - {name: left_shin, shape: {type: cylinder, axis: z, length: 0.3817, radius: 0.0434}}
  - {name: right_upper_arm, shape: {type: cylinder, axis: z, length: 0.2276, radius: 0.0427}}
  - {name: right_lower_arm, shape: {type: cylinder, axis: z, length: 0.2263, radius: 0.0293}}
  - {name: right_thigh, shape: {type: cylinder, axis: z, length: 0.4213, radius: 0.0789}}
  - {name: right_shin, shape: {type: cylinder, axis: z, length: 0.3817, radius: 0.0434}}
  - {name: left_hand, shape: {type: ellipsoid, semi_axes: [0.025, 0.045, 0.085]}}
  - {name: right_hand, shape: {type: ellipsoid, semi_axes: [0.025, 0.045, 0.085]}}
  - {name: left_foot, shape: {type: ellipsoid, semi_axes: [0.045, 0.12, 0.035]}}
  - {name: right_foot, shape: {type: ellipsoid, semi_axes: [0.045, 0.12, 0.035]}}
  - {name: hips, shape: {type: ellipsoid, semi_axes: [0.1674, 0.1197, 0.0841]}}

joints:
  # Spherical joints: angles (x, y, z) about the torso's axes, R_rel = Rz Ry Rx.
  # x > 0 swings a hanging limb backward (+y) and bows the head forward (-y);
  # y > 0 swings a limb toward -x (outward on the right, inward on the left);
  # z twists a segment about its own long axis.
  - {name: neck, type: spherical, head: torso, tail: head,
     head_anchor: [0, 0.0373, 0.1501], tail_anchor: [0, 0.0577, -0.1301],
     range_deg: [[-50, 60], [-40, 40], [-70, 70]]}
  - {name: left_shoulder, type: spherical, head: torso, tail: left_upper_arm,
     head_anchor: [0.1677, 0.0295, 0.0857], tail_anchor: [0, 0, 0.1138],
     range_deg: [[-170, 60], [-90, 30], [-90, 90]]}
  - {name: left_hip, type: spherical, head: abdomen, tail: left_thigh,
     head_anchor: [0.1104, 0.0318, -0.1201], tail_anchor: [0, 0, 0.21065],
     range_deg: [[-120, 30], [-45, 30], [-45, 45]]}
  - {name: left_elbow, type: revolute, head: left_upper_arm, tail: left_lower_arm,
     head_anchor: [0, 0, -0.1138], tail_anchor: [0, 0, 0.11315],
     axis: [-1, 0, 0], range_deg: [[0, 150]]}  # positive flexes (hand forward)
  - {name: left_knee, type: revolute, head: left_thigh, tail: left_shin,
     head_anchor: [0, 0, -0.21065], tail_anchor: [0, 0, 0.19085],
     axis: [1, 0, 0], range_deg: [[0, 150]]}  # positive flexes (foot backward)
  - {name: left_wrist, type: spherical, head: left_lower_arm, tail: left_hand,
     head_anchor: [0, 0, -0.11315], tail_anchor: [0, 0, 0.085],
     range_deg: [[-80, 80], [-40, 40], [-90, 90]]}
  - {name: left_ankle, type: spherical, head: left_shin, tail: left_foot,
     head_anchor: [0, 0, -0.19085], tail_anchor: [0, 0.06, 0.035],
     range_deg: [[-50, 40], [-30, 30], [-30, 30]]}
  - {name: right_shoulder, type: spherical, head: torso, tail: right_upper_arm,
     head_anchor: [-0.1677, 0.0295, 0.0857], tail_anchor: [0, 0, 0.1138],
     range_deg: [[-170, 60], [-30, 90], [-90, 90]]}
  - {name: right_hip, type: spherical, head: abdomen, tail: right_thigh,
     head_anchor: [-0.1104, 0.0318, -0.1201], tail_anchor: [0, 0, 0.21065],
     range_deg: [[-120, 30], [-30, 45], [-45, 45]]}
  - {name: right_elbow, type: revolute, head: right_upper_arm, tail: right_lower_arm,
     head_anchor: [0, 0, -0.1138], tail_anchor: [0, 0, 0.11315],
     axis: [-1, 0, 0], range_deg: [[0, 150]]}  # positive flexes (hand forward)
  - {name: right_knee, type: revolute, head: right_thigh, tail: right_shin,
     head_anchor: [0, 0, -0.21065], tail_anchor: [0, 0, 0.19085],
     axis: [1, 0, 0], range_deg: [[0, 150]]}  # positive flexes (foot backward)
  - {name: right_wrist, type: spherical, head: right_lower_arm, tail: right_hand,
     head_anchor: [0, 0, -0.11315], tail_anchor: [0, 0, 0.085],
     range_deg: [[-80, 80], [-40, 40], [-90, 90]]}
  - {name: right_ankle, type: spherical, head: right_shin, tail: right_foot,
     head_anchor: [0, 0, -0.19085], tail_anchor: [0, 0.06, 0.035],
     range_deg: [[-50, 40], [-30, 30], [-30, 30]]}
  - {name: lumbar, type: spherical, head: abdomen, tail: hips,
     head_anchor: [0, 0.0318, -0.1201], tail_anchor: [0, 0.0059, 0.0183],
     range_deg: [[-20, 20], [-20, 20], [-20, 20]]}
  - {name: thoracic, type: spherical, head: torso, tail: abdomen,
     head_anchor: [0, 0.035, -0.1501], tail_anchor: [0, 0.035, 0.1201],
     range_deg: [[-10, 10], [-10, 10], [-10, 10]]}

sites:
  - {name: pelvis, segment: abdomen, offset: [0, 0.0318, -0.1201]}  # midpoint of the hip joints
  - {name: thorax, segment: torso, offset: [0, 0.0373, 0.1501]}  # base of the neck (the neck joint)
  - {name: head, segment: head, offset: [0, 0, 0.1301]}  # top of the head
