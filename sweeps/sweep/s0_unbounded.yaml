# @package _global_
# Figure s0_unbounded: ToM against black-box model-based (MB-I) without control bounds (scenario
# merge_unbounded), against the default human (analysis/s0_unbounded.py).
#   python -m hri_bench -m +sweep=s0_unbounded [scale=paper]
# Trials run in the order of hydra.sweeper.params: sizes largest first and the costliest learners first, so
# that the short trials fill the workers' tails (longest-processing-time-first scheduling).
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: 50,0
    seed: "0"
  paper:
    n_samples: 2000,1000,500,200,100,0
    seed: range(5)
hydra:
  sweeper:
    params:
      scenario: merge_unbounded
      human: default
      n_samples: ${design.${scale}.n_samples}
      learner: mb_i,tom
      seed: ${design.${scale}.seed}
