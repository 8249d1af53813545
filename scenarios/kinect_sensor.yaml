description: straight corridor, EXIT to room 604 (~17 m), depth through the Kinect v1 model (range 0.8-4 m, noise, missing readings), a table by the wall
world:
  generate: {seed: 2, layout: double, rooms: 20}
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "604"
obstacles:
  items:
    # A furniture mesh (any format assimp reads) beside the route, against the south wall.
    - {shape: mesh, mesh: assets/table.obj, route_fraction: 0.5, offset_m: 1.0}
sensors: {width: 320, height: 240, rate_hz: 30, model: kinect_v1}
time_limit_s: 60
seed: 2
# save_frames: tum records what the stack saw as a TUM RGB-D log (tum/ in the run folder).
pass: {goal_radius_m: 1.0}
