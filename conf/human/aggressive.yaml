# "Aggressive": the robot's car-avoidance Gaussian has its sign flipped (a reward) and its centre moved to a
# spot in front of the robot: the human wants to stay ahead of it. Trucks are still avoided.
defaults:
  - default
  - _self_
name: aggressive
attraction:
  weight: 100.0          # = -weights.car: the avoidance term with its sign flipped
  offset_along: 0.1      # the spot is one car length ahead of the robot's centre
  sigma_across: 0.04     # the human's car Gaussian (scenario.features)
  sigma_along: 0.04
