description: a box and a cylinder on alternate sides of the corridor
world:
  generate: {seed: 2, layout: double, rooms: 20}
# At the east EXIT door (the parser does not read the EXIT label yet; a label start would be an
# honest "label not parsed" failure).
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "606"
obstacles:
  items:
    - {shape: box, route_fraction: 0.3, offset_m: 0.35, size_m: [0.5, 0.5, 0.9]}
    - {shape: cylinder, route_fraction: 0.65, offset_m: -0.35, radius_m: 0.25, height_m: 1.2}
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 80
seed: 6
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 1.0}
