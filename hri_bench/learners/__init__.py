"""Learners: each turns data from a human into a robot policy (registered by name).

`base` is the common floor every family imports (TrialSetup, Learner, TrainedLearner); above it one
package per family, the way stable-baselines3 keeps `common/` below one folder per algorithm:
`baselines` (oracle, constant_velocity: no data), `tom/` (IRL + planning through best responses),
`blackbox/` (the network human model and mb_off / mb_on / mb_i / mb_n) and `ppo/` (model-free).
The registry imports every module of this package and its subpackages, so a new learner is one new file.
"""
