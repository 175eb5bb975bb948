name: drawback_extension
description: >
  Drawback 2 (Fig. 6): a point obstacle near the extension of link two past
  the shoulder, 0.15 m behind it and 0.07 m off its axis; link two is tilted
  60 degrees and the tip is held (planar, as in Section 6.1). The line model
  sees the obstacle 0.03 m away and moves the arm; the exact capsule's nearest
  point is the shoulder, which no joint moves, so it does not react.
duration: 5.0
q0_deg: [0.0, -60.0, 0.0, -35.0, 0.0, -10.0, 0.0]
obstacles:
  - {name: ob, position: [-0.1649, 0.0, 0.2856], radius: 0.0}
trajectory:
  displacement: [0.0, 0.0, 0.0]
control:
  nonlinear_terms: full
  null_space: strict
  active_joints: [2, 4, 6]
  task_axes: [x, z]
avoidance:
  objective: exponential
  escape_velocity: 5.0
  distance_model: line
  links: [2]
