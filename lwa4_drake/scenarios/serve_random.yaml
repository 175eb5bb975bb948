name: serve_random
description: >
  Meal serving: a seated 50th-percentile man (person/anthropometry.py)
  faces the arm across its workspace, seat 0.62 m in front of the base and 0.3 m
  below it. The spoon (the tool) starts at the bowl beside his right hand, goes to
  7 cm in front of his mouth at 0.15 m/s, slowing to 0.06 m/s over the last 0.1 m
  (assistive feeding practice, SPEC §11), waits 3 s and comes back. The arm starts
  inside its joint limits (joint 2 0.2 rad short of its 2.12 rad) and stays within
  them (the filter's hard limit rows); the filter may slow, stop or back the spoon
  along its path (time scaling, 10 s of allowed delay), and bounds the arm's speed
  towards each body region by ISO/TS 15066's power and force limits (safety.pfl).
  He moves at random (seeded keyframes, part speeds up to 1 m/s, from 1 s).
  The escape velocity (18) with a 0.1 m decay acts on every (link, body part) pair;
  the safety filter holds 30 mm from every part, 5 mm for the tool against the head.
presets: [limits]
duration: 12.0
q0_deg: [-75.7, 110.0, 104.2, -81.8, 7.7, -56.2, -96.5]
trajectory:
  target: mouth
  peak_speed: 0.15
  acceleration: 0.3
  start_time: 0.5
  return_after: 3.0
  approach_speed: 0.06
  approach_distance: 0.1
control:
  gains: {kp: 200.0, kv: 200.0, kn: 170.0}
  nonlinear_terms: full
  null_space: strict
  period: 0.001
avoidance:
  objective: exponential
  escape_velocity: 1.0
  decay_length: 0.1
  distance_model: capsule
  links: [1, 2, 3, 4]
  look_ahead_time: 0.3
safety:
  clearance: 0.03
  activation_distance: 0.15
  pfl: true
person:
  enabled: true
  seat_position: [0.62, 0.0, -0.3]
  seat_yaw_deg: 180.0
  percentile: p50
  motion: random
  motion_start: 1.0
  spoon_standoff: 0.07
  tool_head_clearance: 0.005
perception:
  # with perception.enabled, the margins assume each part's bound in the random motion,
  # not in the everyday ones (person/motion_bounds.py); a face camera watches the head
  # (90 Hz, 20 ms late: perception/fused_view.py)
  part_bounds: random
  face: {enabled: true}
