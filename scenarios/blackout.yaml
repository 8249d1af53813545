description: blackout - on long_route's floor, 12 s in, both cameras see nothing for 3 s while the walker walks on; the pose must be back within 0.5 m in 5 s
world:
  generate: {seed: 2, layout: loop, rooms: 20}
# At the EXIT door (see default.yaml).
start: {x: 26.35, y: 4.2, heading_deg: 90}
goal: "606"
sensors: {width: 320, height: 240, rate_hz: 30, model: kinect_v1}
time_limit_s: 120
seed: 7
faults:
  - {kind: blackout, at_s: 12, duration_s: 3}
# Issue #13's target: back within 0.5 m in 5 s.
pass: {goal_radius_m: 1.0, max_recovery_s: 5}
