# The paper's "no control bounds" variant of merge: the bounded-control feature is dropped from the
# robot's and the human's rewards; a quadratic effort cost (the original simulator's control term) keeps
# plans finite. Its weight gives the robot about the same top speed as the bounded scenario.
defaults:
  - merge
  - _self_
name: merge_unbounded
control_bounds: false
effort_weight: -0.6
