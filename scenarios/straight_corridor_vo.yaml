description: straight corridor, EXIT to room 604 (~17 m), guided on visual odometry alone (Kinect v1 depth)
world:
  generate: {seed: 2, layout: double, rooms: 20}
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "604"
sensors: {width: 320, height: 240, rate_hz: 30, model: kinect_v1}
# Our odometry on the waist camera, started from the true start pose: no truth after the first frame.
localization: vo
time_limit_s: 60
seed: 2
pass: {goal_radius_m: 1.0}
