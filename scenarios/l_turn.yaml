description: L-shaped floor, from room 608 round the corner to room 612
world:
  generate: {seed: 7, layout: L, rooms: 20}
start: {label: "608"}
goal: "612"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 60
seed: 3
pass: {goal_radius_m: 1.0, max_collisions: 0}
