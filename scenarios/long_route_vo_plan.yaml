description: long_route in localisation mode vo+plan (visual odometry corrected by plan matching), Kinect v1 depth
world:
  generate: {seed: 2, layout: loop, rooms: 20}
# At the EXIT door (see default.yaml).
start: {x: 26.35, y: 4.2, heading_deg: 90}
goal: "606"
sensors: {width: 320, height: 240, rate_hz: 30, model: kinect_v1}
time_limit_s: 90
seed: 7
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 1.0}
localization: vo+plan
