# The paper's merge task: robot in the middle lane ahead of the human; trucks ahead of the robot in the
# middle and right lanes. Values the paper does not give are chosen here (see docs in hri_bench/world/).
name: merge
dt: 0.1                  # s per step (original simulator)
friction: 1.0            # v += dt (a - friction v): with it the features alone give a top speed (original simulator)
min_speed: 0.0           # speed floor: cars brake to a stop but do not reverse (null disables); smooth, see dynamics.py
episode_steps: 50        # 5 s episodes: every method's cumulative reward is comparable
robot_lane: 1            # middle
human_sees_trucks: true  # trucks count as other vehicles in the human's car-proximity feature
road:
  lane_width: 0.13
  centres: [-0.13, 0.0, 0.13]
car: {length: 0.10, width: 0.05}         # collision box (centre distance |dy| < length, |dx| < width)
trucks:
  lanes: [1, 2]          # middle and right
  ahead: 0.5             # truck centres this far ahead of the robot at the start
  speed: 0.5             # slower than the cars
  length: 0.25
  width: 0.06
features:                # shape constants shared by the robot's and the human's features
  sigma_car_along: 0.04      # isotropic in the ToM model; 0.05 x weight 50 coupled adjacent lanes (human trailed the robot)
  sigma_car_across: 0.04
  car_offset_along: 0.0
  sigma_lane: 0.0325
  wall_scale: 0.01
  control_scale: 0.05
  a_max: 1.0
  w_max: 1.0
  sigma_truck_along: 0.5     # long reach behind the truck: being stuck behind it costs within the 0.5 s horizon
  sigma_truck_across: 0.05
robot_weights:           # robot reward: the human's features for the robot, plus the truck penalty
  car: -100.0
  lane: -3.0
  progress: 25.0
  control: -5.0           # a smoother robot: top speed ~0.80 against the human's ~0.87 (the human must be faster)
  offroad: -50.0
  truck: -20.0
train:                   # initial-state distribution of data collection (lanes: 0 left, 1 middle)
  human_lanes: [0, 1]
  gap: [0.05, 0.5]
  min_gap_same_lane: 0.2   # a human in the robot's (middle) lane starts clear of it
  human_speed: [0.85, 1.0]
  robot_speed: [0.75, 0.85]
test:                    # the fixed test episodes (hri_bench/world/scenario.py TestDesign explains the design)
  human_lanes: [0, 1]    # left, or behind the robot in its (middle) lane ...
  lane_weights: [0.8, 0.2]   # ... mostly left: the merge in front of the human is the task
  gap: [0.05, 0.3]       # within the training range [0.05, 0.5]
  close_gap: 0.15        # below it the merge is decided by the human making room (premise table: gaps <= ~0.15) ...
  close_fraction: 0.75   # ... so 3 in 4 episodes start there
  human_speed: [0.85, 1.0]   # both speeds as in training
  robot_speed: [0.75, 0.85]
  min_gap_same_lane: 0.2
  seed: 1234
control_bounds: true     # false (merge_unbounded): no bounded-control feature, quadratic effort instead
effort_weight: 0.0
