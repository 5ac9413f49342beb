# "Panicking": the bounded-controls human (a_max/2, omega_max/2) that stops at once when another vehicle is
# fewer than 2 car lengths behind it in its lane.
defaults:
  - default
  - _self_
name: panicking
features:
  a_max: 0.5
  w_max: 0.5
model: plan              # true model: its current plan (like ToM's); rollout = its closed loop, ~5-30x slower
panic:
  car_lengths: 2.0       # paper: fewer than 2 car lengths (scenario.car.length each), centre to centre
  lateral: 0.065         # "behind" = within half a lane width across the road (in the human's lane)
  brake: 1.0             # full braking a = -brake (the unmodified bound), omega = 0, while the rule holds
