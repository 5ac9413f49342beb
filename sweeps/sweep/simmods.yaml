# @package _global_
# Figure simmods: ToM, MB-I and MB-N (data of a robot planning with the unmodified model) against each
# modified human but the aggressive one, which has its own figure (analysis/simmods.py). Smoke runs one.
#   python -m hri_bench -m +sweep=simmods [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    human: nonisotropic
    n_samples: 0,50
    seed: "0"
  paper:
    human: obstructed_view,lane_prediction,myopic,nonisotropic,bounded_controls,blindspot_protective,panicking
    n_samples: 0,100,200,500,1000,2000
    seed: range(5)
hydra:
  sweeper:
    params:
      human: ${design.${scale}.human}
      learner: tom,mb_i,mb_n
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
