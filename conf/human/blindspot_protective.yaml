# "Blindspot-Protective": the default human plus Gaussian costs of another car in its blind spots.
defaults:
  - default
  - _self_
name: blindspot_protective
blindspots:
  spots: [[-0.13, -0.08], [0.13, -0.08]]   # [across (+ right), along (+ ahead)] from the human: one lane over, behind
  weight: -50.0                             # half the car-avoidance weight, per spot
  sigma_across: 0.04
  sigma_along: 0.06
