# A long featureless corridor (issue #13): on a double-loaded floor a 20 m stretch of the corridor has
# no door on either side, only blank walls (the floor is otherwise default's kind). The walker leaves
# room 616, among doors 7 m east of the stretch, and walks its whole length to room 613, the second
# door after it on the same side (~38 m): along the stretch the depth sees two parallel walls that fix
# nothing along the corridor and no sign can be read, so the stack must carry its position through on
# odometry and then pick the right door among the first ones after it.
description: featureless corridor - a 20 m doorless stretch with blank walls on both sides; from room 616 along all of it to 613 (~38 m)
world:
  generate: {seed: 2, layout: double, rooms: 20, blank_corridor_m: 20}
# "Leaving room 616": at its door, facing along the route (west).
start: {label: "616"}
goal: "613"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 90
seed: 6
# The corridor walks' contact budget (see straight_corridor.yaml), and issue #13's target of no
# confident wrong guidance.
pass: {goal_radius_m: 1.0, max_confident_wrong_s: 0}
