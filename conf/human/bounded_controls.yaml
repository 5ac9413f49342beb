# "Bounded-Controls": the human's control bounds halved (a_max/2, omega_max/2 of the scenario's 1.0).
defaults:
  - default
  - _self_
name: bounded_controls
features:
  a_max: 0.5
  w_max: 0.5
