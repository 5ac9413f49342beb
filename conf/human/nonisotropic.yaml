# "Nonisotropic-Distance": the car-avoidance Gaussian is longer along the lane than across it (comfortable
# with cars beside, not in its own lane). Values: the original simulator's heading-aligned Gaussian.
defaults:
  - default
  - _self_
name: nonisotropic
features:
  sigma_car_along: 0.07
  sigma_car_across: 0.03
