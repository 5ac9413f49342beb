name: merge
dt: 0.1
friction: 1.0
min_speed: 0.0
episode_steps: 50
robot_lane: 1
human_sees_trucks: true
road:
  lane_width: 0.13
  centres:
  - -0.13
  - 0.0
  - 0.13
car:
  length: 0.1
  width: 0.05
trucks:
  lanes:
  - 1
  - 2
  ahead: 0.5
  speed: 0.5
  length: 0.25
  width: 0.06
features:
  sigma_car_along: 0.04
  sigma_car_across: 0.04
  car_offset_along: 0.0
  sigma_lane: 0.0325
  wall_scale: 0.01
  control_scale: 0.05
  a_max: 1.0
  w_max: 1.0
  sigma_truck_along: 0.5
  sigma_truck_across: 0.05
robot_weights:
  car: -100.0
  lane: -3.0
  progress: 25.0
  control: -5.0
  offroad: -50.0
  truck: -20.0
train:
  human_lanes:
  - 0
  - 1
  gap:
  - 0.05
  - 0.5
  min_gap_same_lane: 0.2
  human_speed:
  - 0.85
  - 1.0
  robot_speed:
  - 0.75
  - 0.85
test:
  human_lanes:
  - 0
  - 1
  lane_weights:
  - 0.8
  - 0.2
  gap:
  - 0.05
  - 0.3
  close_gap: 0.15
  close_fraction: 0.75
  human_speed:
  - 0.85
  - 1.0
  robot_speed:
  - 0.75
  - 0.85
  min_gap_same_lane: 0.2
  seed: 1234
control_bounds: true
effort_weight: 0.0
