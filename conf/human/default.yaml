# The ToM-exact ground-truth human: T-step best response to the robot's whole plan, executes the first
# action, replans. Weights tuned to natural driving (README, "The merge premise").
name: default
horizon: 5
weights:
  car: -100.0
  lane: -3.0
  progress: 35.0         # top speed ~0.87
  control: -1.0
  offroad: -50.0          # firm walls: at -10 a human dodging a close merge left the road by 1 cm
features: {}             # overrides of scenario.features for this human (modified humans use it)
