description: the real CMU-Q CS corridor plan with its annotations (skipped when ../shared/data is absent)
world:
  plan: ${shared}/data/floorplans_cmuq/CS-corridor-labelled.png
  annotations: ${shared}/data/floorplans_cmuq/CS-Corridor.json
  scale_m_per_px: 0.02
start: {label: "1014"}
goal: "1007"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 80
seed: 10
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 1.2}
