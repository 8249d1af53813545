description: room 605's door is walled up on the plan; expect a clean "no route" outcome and a spoken message
world:
  generate: {seed: 2, layout: double, rooms: 20, seal_doors: ["605"]}
# At the east EXIT door (the parser does not read the EXIT label yet; a label start would be an
# honest "label not parsed" failure).
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "605"
expect: no_route
sensors: {width: 320, height: 240, rate_hz: 30}
time_limit_s: 30
seed: 9
