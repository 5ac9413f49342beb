# "Aggressive": the robot's car-avoidance Gaussian has its sign flipped (a reward) and its centre moved to a
# spot in front of the robot: the human wants to stay ahead of it. Trucks are still avoided. hri_bench/humans/
# aggressive.py explains the spot's distance and the contact avoidance.
defaults:
  - default
  - _self_
name: aggressive
attraction:
  weight: 100.0          # = -weights.car: the avoidance term with its sign flipped
  offset_along: 0.2      # the spot is two car lengths ahead of the robot's centre, clear of the collision box (0.1)
  sigma_across: 0.04     # the human's car Gaussian (scenario.features)
  sigma_along: 0.04
contact:                 # short-range avoidance of the robot car: it fights for the spot, it does not ram
  weight: 100.0          # = -weights.car
  sigma_across: 0.02     # within the collision box (half width 0.025) ...
  sigma_along: 0.03      # ... (half length 0.05): no reach beyond it
