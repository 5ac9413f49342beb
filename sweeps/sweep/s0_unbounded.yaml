# @package _global_
# Figure s0_unbounded: ToM against black-box model-based (MB-I) without control bounds (scenario
# merge_unbounded), against the default human (analysis/s0_unbounded.py).
#   python -m hri_bench -m +sweep=s0_unbounded [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: 0,50
    seed: "0"
  paper:
    n_samples: 0,100,200,500,1000,2000
    seed: range(5)
hydra:
  sweeper:
    params:
      scenario: merge_unbounded
      human: default
      learner: tom,mb_i
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
