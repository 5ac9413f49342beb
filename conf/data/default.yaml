# Data collection (hri_bench/data/collect.py). n_samples (top level) counts executed *interaction* steps;
# isolation pre-training data is separate and the same for every learner that uses it.
episode_steps: 50          # collection episodes as long as test episodes; the last one is cut to the budget
isolation:                 # the human drives alone: pre-training data of tom and every mb_*
  n_samples: 1000
  human_lanes: [0, 1, 2]
  lateral_offset: 0.04     # start up to this far from the lane centre (so lane keeping shows in the data)
  heading_offset: 0.1      # rad, either side of straight up the road
  human_speed: [0.5, 1.1]  # below and above the human's top speed (~0.87): acceleration and braking
  robot_behind: 3.0        # robot starts this far behind (constant velocity): ~75 sigma_car, beyond every feature's reach
off_policy:                # the robot keeps a constant velocity near the human (tom, mb_off)
  robot_lanes: [0, 1, 2]
  human_lanes: [0, 1]
  relative_y: [-0.3, 0.3]  # robot start minus human start, along the road
  min_gap_same_lane: 0.15  # in one lane, the two start at least this far apart
  robot_speed: [0.7, 1.0]
  human_speed: [0.85, 1.0]
