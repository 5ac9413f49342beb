# Black-box model-based, on-policy (paper "MB-ON"): the mb_off network and training, fitted iteratively:
# each round the robot plans through the current network against the true human, the executed steps join
# the data, the network is fitted again. n_samples is the total over rounds.
defaults:
  - mb_off                 # network and training as mb_off (learner/mb_off.yaml)
  - _self_
name: mb_on
schedule:
  iterations: 5            # rounds of collect -> fit
  fractions: null          # share of n_samples per round (list of `iterations` numbers summing to 1); null: equal
