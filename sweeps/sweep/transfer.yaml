# @package _global_
# Figure transfer: models trained against the default human (train_human), evaluated against each modified
# human without retraining (analysis/transfer.py). Data and training use train_human, so every model is the
# one the s0 sweep trained and cached (run s0 first); the default human is the reference. Evaluated at the
# largest s0 sample size.
#   python -m hri_bench -m +sweep=transfer [scale=paper]
defaults:
  - /scale: smoke
  - /human@train_human: default
design:
  smoke:
    human: default,myopic,aggressive
    n_samples: "50"
    seed: "0"
  paper:
    human: default,obstructed_view,lane_prediction,myopic,nonisotropic,bounded_controls,blindspot_protective,panicking,aggressive
    n_samples: "2000"
    seed: range(5)
hydra:
  sweeper:
    params:
      human: ${design.${scale}.human}
      learner: tom,mb_i
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
