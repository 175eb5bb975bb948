name: two_obstacles
description: >
  Section 6.1 (Figs 8-10): two point obstacles ob1 = (0.04, 0, 0.65) and
  ob2 = (0.14, 0, 0.32); joints 1, 3, 5, 7 held at q0, joints 2, 4, 6 move;
  the tip is held at its initial x-z position, so all motion is self-motion.
  Full N and the strict null-space law keep the tip exactly still (SPEC §3), so
  the distances show the objective alone. The paper gives no v_m: 5, with the
  reciprocal gain matched to start at the same escape speed (avoidance.gain
  left empty); lambda = 1 m is eq. (18) with d in metres. Only link two takes
  part, as in the paper's gradient (d2/d2^2) + (d1/d1^2).
duration: 10.0
obstacles:
  - {name: ob1, position: [0.04, 0.0, 0.65], radius: 0.0}
  - {name: ob2, position: [0.14, 0.0, 0.32], radius: 0.0}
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
