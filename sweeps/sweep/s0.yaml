# @package _global_
# Figure s0: test reward against samples of interaction for the model-based learners against the ground-truth
# (default) human, and sample trajectories (analysis/s0.py). The paper trains each 5 times per sample size.
# PPO's arm has budgets orders of magnitude larger and 4 seeds: Hydra's sweeper runs one cartesian product,
# so it is its own sweep, s0_ppo (the figure draws both).
#   python -m hri_bench -m +sweep=s0 [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    learner: tom,mb_off,mb_on,mb_i
    n_samples: 0,50
    seed: "0"
  paper:
    learner: tom,mb_off,mb_on,mb_i
    n_samples: 0,100,200,500,1000,2000
    seed: range(5)
hydra:
  sweeper:
    params:
      human: default
      learner: ${design.${scale}.learner}
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
