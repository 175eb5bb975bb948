name: benchmark
description: >
  Section 6.2 (Figs 11-15): one point obstacle X_O = (0, -0.06, 0.6); the tip
  tracks a straight line in -x with a trapezoidal speed profile, position only;
  v_m = 20, K_v = K_p = 200, K_N = 170, gravity-only N. The paper gives no
  path: ours is 0.6 m in -x (tip x from 0.49 to -0.11 m), peak speed 0.24 m/s
  (the middle of Fig. 17's speeds), 0.3 m/s^2; the motion lasts 3.3 s, and at
  small v_m link two passes the obstacle at t = 1 s, as in Fig. 16.
duration: 6.0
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
  period: 0.001
avoidance:
  objective: exponential
  escape_velocity: 20.0
  decay_length: 1.0
  distance_model: capsule
  links: [1, 2, 3, 4]
