description: high_perception_error with sensed localisation (mode full), the walker who localises the motors badly (25 deg) and reacts late (0.8 s)
world:
  generate: {seed: 2, layout: double, rooms: 20}
# At the east EXIT door (see high_perception_error.yaml).
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "604"
walker: {perception_sigma_deg: 25, latency_s: 0.8, latency_jitter_s: 0.2, miss_probability: 0.2}
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 80
seed: 8
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 1.0}
localization: full
