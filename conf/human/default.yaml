# The ToM-exact ground-truth human: T-step best response to the robot's whole plan, executes the first
# action, replans. Weights were tuned to natural driving (see README, "The merge premise").
name: default
horizon: 5
weights:
  car: -50.0
  lane: -5.0
  progress: 25.0
  control: -1.0
  offroad: -10.0
features: {}             # overrides of scenario.features for this human (modified humans use it)
