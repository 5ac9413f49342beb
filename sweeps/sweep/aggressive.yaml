# @package _global_
# Figure aggressive: rewards and sample trajectories against the aggressive human, with the robot's
# predictions of the human drawn beside what the human did (analysis/aggressive.py).
#   python -m hri_bench -m +sweep=aggressive [scale=paper]
# Trials run in the order of hydra.sweeper.params: sizes largest first and the costliest learners first, so
# that the short trials fill the workers' tails (longest-processing-time-first scheduling).
defaults:
  - /scale: smoke
design:
  smoke:
    learner: mb_i,tom
    n_samples: 50,0
    seed: "0"
  paper:
    learner: mb_i,mb_n,tom
    n_samples: 2000,1000,500,200,100,0
    seed: range(5)
hydra:
  sweeper:
    params:
      human: aggressive
      n_samples: ${design.${scale}.n_samples}
      learner: ${design.${scale}.learner}
      seed: ${design.${scale}.seed}
