# Theory of mind (paper "ToM"): IRL of the human's reward weights by continuous inverse optimal control with
# locally optimal examples (Levine & Koltun 2012) over T-step segments of executed actions, pre-trained on
# isolation data (data.isolation), then fitted on the union with n_samples off-policy steps (data.off_policy,
# the same data as mb_off). Plans with the trial's nested planner against best responses under the learned
# weights, with the default human's feature shapes and horizon T = planner.horizon (hri_bench/learners/tom/learner.py).
name: tom
# Weights are learned as shape x rationality (hri_bench/irl/prior.py): the shape's `reference` weight is fixed
# at its prior mean, the rationality (overall scale) is free, a Gaussian prior acts on the other shape weights.
# Prior mean: one magnitude for all, signs from what each feature means (costs < 0, progress > 0) and nothing
# else about the simulated human. Isolation data carry no car-proximity signal (the robot is parked 3.0 behind,
# exp(-0.5 (3/0.04)^2) = 0 in float64), so after pre-training car stays exactly at its prior mean: nonzero,
# as in the paper. merge_unbounded swaps control for effort, whose prior mean is the scenario's effort_weight.
prior_mean: {car: -10.0, lane: -10.0, progress: 10.0, control: -10.0, offroad: -10.0}
prior_std: 100.0           # 10x the prior magnitude: weak, the data decide every weight they inform
reference: progress        # the shape weight held at its prior mean (the unit of the shape)
hessian_reg: 0.1           # Laplace term uses -H + reg I (the original simulator's IRL: H - 0.1 I)
segment_stride: 1          # a segment starts at every step with t % stride == 0 (T: non-overlapping windows)
derivative_chunk: 512      # segments per batched autograd call of the feature derivatives
optimiser:                 # damped Newton on the log posterior (hri_bench/irl/fit.py)
  max_iter: 100
  tol: 1.0e-9              # stop when the Newton decrement (predicted gain, nats) is below this
  max_backtracks: 60
  armijo: 1.0e-4
