name: two_obstacles
description: >
  Section 6.1 (Figs 8-10): two point obstacles ob1 = (0.04, 0, 0.65) and
  ob2 = (0.14, 0, 0.32); joints 1, 3, 5, 7 held at q0, joints 2, 4, 6 move;
  the tip is held at its initial x-z position, so all motion is self-motion.
duration: 10.0
obstacles:
  - {name: ob1, position: [0.04, 0.0, 0.65], radius: 0.0}
  - {name: ob2, position: [0.14, 0.0, 0.32], radius: 0.0}
trajectory:
  displacement: [0.0, 0.0, 0.0]
control:
  nonlinear_terms: full
  null_space: paper
  active_joints: [2, 4, 6]
  task_axes: [x, z]
avoidance:
  objective: exponential
  escape_velocity: 1.0
  distance_model: line
  links: [2]
