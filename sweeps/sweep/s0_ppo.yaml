# @package _global_
# Figure s0, model-free arm: PPO against the default human (paper: 4 runs per budget, "several orders of
# magnitude" more data). Budgets are env steps, used in whole rollouts of 2048 (learner/ppo.yaml); largest
# first, so that the long runs cache the smaller budgets' models on their way (hri_bench/learners/ppo/learner.py).
#   python -m hri_bench -m +sweep=s0_ppo [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: 8192,2048
    seed: "0"
  paper:
    n_samples: 1000000,500000,200000,100000,50000,20000,10000
    seed: range(4)
hydra:
  sweeper:
    params:
      human: default
      learner: ppo
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
