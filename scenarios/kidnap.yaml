description: kidnap - on long_route's floor, 16 m into the walk, the walker is carried 10 m back along the corridor (heading kept) and the stack is not told; it must notice and find the walker again
world:
  generate: {seed: 2, layout: loop, rooms: 20}
# At the EXIT door (see default.yaml).
start: {x: 26.35, y: 4.2, heading_deg: 90}
goal: "606"
sensors: {width: 320, height: 240, rate_hz: 30, model: kinect_v1}
time_limit_s: 120
seed: 7
# 16 m walked is west along the y = 9 corridor at about (14.5, 8.8) (on a walk with the start known
# that was 18 s in; found from the EXIT label, the walk sets off seconds later): put back at
# (24.5, 9.0). By distance, so how long the start takes does not change where the kidnap happens.
faults:
  - {kind: kidnap, after_m: 16, to: {x: 24.5, y: 9.0}}
# Issue #13's targets: found again within 10 m of walking, no confident wrong guidance.
pass: {goal_radius_m: 1.0, max_recovery_m: 10, max_confident_wrong_s: 0}
