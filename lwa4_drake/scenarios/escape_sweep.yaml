name: escape_sweep
description: >
  Section 6.2 (Fig. 16): the benchmark task with the escape velocity v_m swept
  from 0.1 to 20 (lwa4-sim sweep escape sets avoidance.escape_velocity).
duration: 5.0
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
