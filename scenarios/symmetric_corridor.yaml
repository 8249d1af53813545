# A symmetric corridor only a sign disambiguates (issue #13): a double-loaded floor whose two sides
# mirror each other under a half turn about the plan's centre (room sizes, doors, an EXIT at each end),
# so the walls and doors seen from the corridor look the same walking either way; only the room
# numbers tell the two directions apart. The walker starts at the centre (the one point the half turn
# keeps), facing south, away from the goal: a pose from the walls alone could as well be the half
# turn of the truth (facing north), where "go to 604" means walking south to 614's door. The stack
# must tell which by the signs, turn the walker round and guide it north to 604.
description: symmetric corridor - a half-turn symmetric double-loaded floor, start at its centre facing away from the goal, 604 ~13 m north; only the door signs tell the directions apart
world:
  generate: {seed: 2, layout: double, rooms: 20, symmetric: on}
# The plan's centre: the corridor runs north-south here (x = 9.43 m is its centre line).
start: {x: 9.425, y: 34.2, heading_deg: -90}
goal: "604"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 60
seed: 5
# The corridor walks' contact budget (see straight_corridor.yaml), and issue #13's target of no
# confident wrong guidance: a stack sure of the mirrored pose would guide the walker south, away.
pass: {goal_radius_m: 1.0, max_confident_wrong_s: 0}
