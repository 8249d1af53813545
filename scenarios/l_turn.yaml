description: L-shaped floor, from room 606 round the corner to room 610 (~17 m)
world:
  generate: {seed: 2, layout: L, rooms: 20}
start: {label: "606"}
goal: "610"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 60
seed: 3
pass: {goal_radius_m: 1.0, max_collisions: 0}
