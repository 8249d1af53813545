description: L-shaped floor, from room 606 round the corner to room 610 (~17 m)
world:
  generate: {seed: 2, layout: L, rooms: 20}
start: {label: "606"}
goal: "610"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 60
seed: 3
# Collisions count every new contact of the body capsule (mostly scrapes at door jambs and corners):
# 6 is the budget of this first loop, to be tightened as guidance improves.
pass: {goal_radius_m: 1.0}
