# @package _global_
# Figure simmods: ToM, MB-I and MB-N (data of a robot planning with the unmodified model) against each
# modified human but the aggressive one, which has its own figure (analysis/simmods.py). Smoke runs one.
#   python -m hri_bench -m +sweep=simmods [scale=paper]
# Trials run in the order of hydra.sweeper.params: sizes largest first and the costliest learners first, so
# that the short trials fill the workers' tails (longest-processing-time-first scheduling).
defaults:
  - /scale: smoke
design:
  smoke:
    human: nonisotropic
    n_samples: 50,0
    seed: "0"
  paper:
    human: obstructed_view,lane_prediction,myopic,nonisotropic,bounded_controls,blindspot_protective,panicking
    n_samples: 2000,1000,500,200,100,0
    seed: range(5)
hydra:
  sweeper:
    params:
      human: ${design.${scale}.human}
      n_samples: ${design.${scale}.n_samples}
      learner: mb_i,mb_n,tom
      seed: ${design.${scale}.seed}
