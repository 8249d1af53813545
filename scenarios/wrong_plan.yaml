# A plan snapshot that is slightly wrong (issue #13): on default's floor the plan the stack parses
# shows a wall across the doors of rooms 603 (north side) and 618 (south side), while the building
# keeps both doors open and signed. The walker goes from the east EXIT to room 616, past (not into)
# both: the depth sees a doorway where the plan has a wall, and the head camera may read signs the
# plan has no door for. The stack must still localise and guide right: no confident wrong guidance.
description: wrong plan - the parsed plan walls over the doors of 603 and 618, which the building keeps open; EXIT to 616 (~22 m) past both
world:
  generate: {seed: 2, layout: double, rooms: 20, plan_walls_over_doors: ["603", "618"]}
# At the east EXIT door (see default.yaml).
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "616"
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 70
seed: 3
# The budgets of the other corridor walks (straight_corridor: 6 contacts), and issue #13's target of no
# confident wrong guidance.
pass: {goal_radius_m: 1.0, max_confident_wrong_s: 0}
