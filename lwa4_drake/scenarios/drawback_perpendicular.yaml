name: drawback_perpendicular
description: >
  Drawback 1 (Figs 4-5): joints 1, 2 and 4 move and the tip's x-z path is
  prescribed, so the only self-motion is a turn of joint 1. The obstacle lies
  in the arm's plane on link two's sweep; its escape velocity is in that plane,
  perpendicular to every velocity joint 1 can give link two, so
  J_cᵀ v has no joint-1 component: no reaction, and link two runs into it.
duration: 10.0
obstacles:
  - {name: ob, position: [0.153, 0.0, 0.429], radius: 0.0}
trajectory:
  displacement: [0.1, 0.0, -0.4]
  peak_speed: 0.06
  acceleration: 0.1
control:
  nonlinear_terms: full
  null_space: strict
  active_joints: [1, 2, 4]
  task_axes: [x, z]
avoidance:
  objective: exponential
  escape_velocity: 5.0
  distance_model: capsule
  links: [2]
