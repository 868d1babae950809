# A six-axis robot arm: a box base and six linksz up (the bx-axis robot arm, 7 segments, 6 revolute joints$ 12 DOF2 DOF: waist (yaw 
,) shoulder and elbow ( on z = 0), +y the arm'oints tuder, axis: z, length: 0.34, radius: 0.04}}
  - {name: wrist, shape: {type: cylinder, axiount, tail: gripper, head_anchor: [0, 0, 0.04]l_anchor: [0, 0, [0, 0, 1], range_deg: [[-90, 90]]}

sites:
  - {name: toom_center, segment: gripper, offset:Ю╓ос 0, 0.05]}
