# @package _global_
# Figure aggressive: rewards and sample trajectories against the aggressive human, with the robot's
# predictions of the human drawn beside what the human did (analysis/aggressive.py).
#   python -m hri_bench -m +sweep=aggressive [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    learner: tom,mb_i
    n_samples: 0,50
    seed: "0"
  paper:
    learner: tom,mb_i,mb_n
    n_samples: 0,100,200,500,1000,2000
    seed: range(5)
hydra:
  sweeper:
    params:
      human: aggressive
      learner: ${design.${scale}.learner}
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
