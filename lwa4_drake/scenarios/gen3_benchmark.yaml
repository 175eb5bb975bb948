name: gen3_benchmark
description: >
  The benchmark on the Kinova Gen3 7-DoF: from Kinova's Home posture (the
  robot file's q0, the tool 0.457 m in front of the base at 0.434 m) the tip tracks a
  straight line 0.5 m in +y with the benchmark's trapezoid (0.24 m/s, 0.3 m/s^2), past a
  sphere of 50 mm beside the forearm (47.8 mm from its capsule at the start), which the
  forearm would sweep through without avoidance (-73.7 mm at v_m = 0, no filter). v_m = 5:
  at the benchmark's v_m = 20 the self-motion drives the joints at 2.3 times their speed
  limits. The safety filter keeps d_s = 10 mm with the arm's joint limits as hard rows
  (joints 1, 3, 5, 7 continuous: speed rows only).
robot: kinova_gen3
duration: 6.0
obstacles:
  - {name: ob, position: [0.2, 0.15, 0.62], radius: 0.05}
trajectory:
  displacement: [0.0, 0.5, 0.0]
  peak_speed: 0.24
  acceleration: 0.3
control:
  gains: {kp: 200.0, kv: 200.0, kn: 170.0}
  nonlinear_terms: gravity
  null_space: paper
  period: 0.001
avoidance:
  objective: exponential
  escape_velocity: 5.0
  decay_length: 1.0
  distance_model: capsule
safety:
  enabled: true
  clearance: 0.01
  joint_limits: true
