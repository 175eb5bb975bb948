name: speed_sweep
description: >
  Section 6.2 (Fig. 17): the benchmark path at v_m = 5 with peak task speeds
  0.06, 0.24 and 0.48 m/s (lwa4-sim sweep speed sets trajectory.peak_speed and
  fits the duration to the motion plus 1 s).
duration: 11.5
obstacles:
  - {name: ob, position: [0.0, -0.06, 0.6], radius: 0.0}
trajectory:
  displacement: [-0.6, 0.0, 0.0]
  peak_speed: 0.24
  acceleration: 0.3
control:
  gains: {kp: 200.0, kv: 200.0, kn: 170.0}
  nonlinear_terms: gravity
  null_space: paper
avoidance:
  objective: exponential
  escape_velocity: 5.0
  links: [1, 2, 3, 4]
