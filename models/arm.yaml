# A six-axis robot arm: a box base and six links, every joint revolute (hinges
# only, the joint type the human models barely use). Written by hand, not
# derived (docs/export.md, "The arm model"); the format is docs/model-format.md.
#
# Arm frame: +z up (the base stands on z = 0), +y the arm's front, +x to its
# right. Rest pose: the arm points straight up. Pitch joints turn about −x, so a
# positive angle swings the links forward (toward +y); roll joints turn about
# +z (counter-clockwise seen from above).

kcgmm_model: 1
name: arm
description: >-
  Six-axis robot arm, 7 segments, 6 revolute joints, 12 DOF: waist (yaw),
  shoulder and elbow (pitch), forearm roll, wrist pitch, flange roll; box base,
  cylinder links, box tool mount and gripper. Arm frame: z up, front +y.
units: metres
root: base
root_center: [0, 0, 0.05]
defaults: {sigma_position: 0.001, sigma_axis: 0.02}

segments:
  # Not square: a square base would have equal second moments in x and y, and
  # its yaw (free against the turret through the waist) would not show.
  - {name: base, shape: {type: box, size: [0.30, 0.20, 0.10]}}
  - {name: turret, shape: {type: cylinder, axis: z, length: 0.16, radius: 0.07}}
  - {name: upper_arm, shape: {type: cylinder, axis: z, length: 0.40, radius: 0.05}}
  - {name: forearm, shape: {type: cylinder, axis: z, length: 0.34, radius: 0.04}}
  - {name: wrist, shape: {type: cylinder, axis: z, length: 0.10, radius: 0.035}}
  # Boxes wider in x than in y, so that the rolls below them show in the voxels.
  - {name: tool_mount, shape: {type: box, size: [0.10, 0.06, 0.08]}}
  - {name: gripper, shape: {type: box, size: [0.14, 0.03, 0.06]}}

joints:
  - {name: waist, type: revolute, head: base, tail: turret, head_anchor: [0, 0, 0.05], tail_anchor: [0, 0, -0.08],
     axis: [0, 0, 1], range_deg: [[-90, 90]]}
  - {name: shoulder, type: revolute, head: turret, tail: upper_arm, head_anchor: [0, 0, 0.08], tail_anchor: [0, 0, -0.20],
     axis: [-1, 0, 0], range_deg: [[-30, 60]]}
  - {name: elbow, type: revolute, head: upper_arm, tail: forearm, head_anchor: [0, 0, 0.20], tail_anchor: [0, 0, -0.17],
     axis: [-1, 0, 0], range_deg: [[0, 100]]}
  - {name: forearm_roll, type: revolute, head: forearm, tail: wrist, head_anchor: [0, 0, 0.17], tail_anchor: [0, 0, -0.05],
     axis: [0, 0, 1], range_deg: [[-90, 90]]}
  - {name: wrist_pitch, type: revolute, head: wrist, tail: tool_mount, head_anchor: [0, 0, 0.05], tail_anchor: [0, 0, -0.04],
     axis: [-1, 0, 0], range_deg: [[-60, 60]]}
  - {name: flange_roll, type: revolute, head: tool_mount, tail: gripper, head_anchor: [0, 0, 0.04], tail_anchor: [0, 0, -0.03],
     axis: [0, 0, 1], range_deg: [[-90, 90]]}

sites:
  - {name: tool_center, segment: gripper, offset: [0, 0, 0.05]}
