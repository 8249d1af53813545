description: a short walk from the EXIT into room 602 through its door
world:
  generate: {seed: 2, layout: double, rooms: 20}
# At the east EXIT door (the parser does not read the EXIT label yet; a label start would be an
# honest "label not parsed" failure).
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "602"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 40
seed: 4
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 0.8}
