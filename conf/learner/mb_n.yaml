# Black-box model-based with unmodified-model data (paper simmods "MB-N"): mb_i, but the mixed-in data come from
# the robot planning with the *unmodified* (default) human's model while the trial's human answers.
defaults:
  - mb_i                       # network, training, rounds and mix as mb_i
  - /human@unmodified: default # the unmodified human (learner.unmodified), whatever human= the trial names
  - _self_
name: mb_n
