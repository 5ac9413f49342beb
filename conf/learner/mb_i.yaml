# Black-box model-based, idealized exploration (paper "MB-I"): mb_on, each round mixing on-policy data with
# data of the robot planning with the true human's model (the oracle policy) from other initial states.
defaults:
  - mb_on                  # network, training and rounds as mb_on
  - _self_
name: mb_i
schedule:
  mix: 0.5                 # share of each round's budget from idealized data (1.0: idealized only); rest on-policy
