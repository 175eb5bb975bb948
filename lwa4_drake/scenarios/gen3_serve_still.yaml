name: gen3_serve_still
description: >
  serve_still on the Kinova Gen3 7-DoF, mounted on the table as the LWA4 is:
  the same seated 50th-percentile man, seat 0.62 m in front of the base and 0.3 m below
  it (a table top about 0.3 m above a wheelchair's seat), his mouth 0.52 m in front of
  the base and 0.38 m above it, the spoon's target 0.47 m from the Gen3's shoulder (its
  reach 0.90 m). On the table the arm reaches him from the front, its links never beside
  his shoulder; mounted on the wheelchair's side its upper arm would pass within the
  filter's activation distance of his right shoulder all the way. The spoon starts at
  the LWA4's bowl, the tool's axis as the LWA4's there (the posture by Drake's
  InverseKinematics nearest the Gen3's Home, rounded to 0.1 deg), goes to 7 cm in front
  of his mouth at 0.15 m/s, slowing to 0.06 m/s over the last 0.1 m, waits 3 s and comes
  back; the filter with the Gen3's joint limits (joints 1, 3, 5, 7 continuous), the scaled
  path and power and force limiting, as in serve_still. He sits still.
robot: kinova_gen3
presets: [limits]
duration: 12.0
q0_deg: [-57.3, 73.2, 158.4, -101.9, -90.0, 104.2, 90.0]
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
  motion: still
  spoon_standoff: 0.07
  tool_head_clearance: 0.005
perception:
  # with perception.enabled, a face camera watches the head (90 Hz, 20 ms late), as a
  # feeding arm's does: its margins are its own (perception/fused_view.py)
  face: {enabled: true}
