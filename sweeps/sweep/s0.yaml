# @package _global_
# Figure s0: test reward against samples of interaction for the model-based learners against the ground-truth
# (default) human, and sample trajectories (analysis/s0.py). The paper trains each 5 times per sample size.
# PPO's arm has budgets orders of magnitude larger and 4 seeds: Hydra's sweeper runs one cartesian product,
# so it is its own sweep, s0_ppo (the figure draws both).
#   python -m hri_bench -m +sweep=s0 [scale=paper]
# Trials run in the order of hydra.sweeper.params: sizes largest first and the costliest learners first, so
# that the short trials fill the workers' tails (longest-processing-time-first scheduling).
defaults:
  - /scale: smoke
design:
  smoke:
    learner: mb_i,mb_on,mb_off,tom
    n_samples: 50,0
    seed: "0"
  paper:
    learner: mb_i,mb_on,mb_off,tom
    n_samples: 2000,1000,500,200,100,0
    seed: range(5)
hydra:
  sweeper:
    params:
      human: default
      n_samples: ${design.${scale}.n_samples}
      learner: ${design.${scale}.learner}
      seed: ${design.${scale}.seed}
