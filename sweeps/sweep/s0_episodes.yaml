# @package _global_
# Powered follow-up of s0 (issue 15): Finding 4's "MB-I gets up to the ToM performance" (mb_i ≈ tom at n = 2000)
# is inconclusive at 5 seeds x 50 episodes, and the power helper (`python -m analysis.power --scale paper`, the
# verdict table's last column) asks for 287 test episodes at the same 5 seeds. This sweep re-runs both arms with
# that many, on one machine (the first 50 test starts are s0's; as in transfer_episodes.yaml, a model missing from
# the cache is trained again). analysis/verdicts.py decides the row from this sweep alone once it holds both arms.
#   python -m hri_bench -m +sweep=s0_episodes [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: "50"
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: "2000"
    n_test_episodes: "287"
    seed: range(5)
hydra:
  sweeper:
    params:
      human: default
      learner: mb_i,tom
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
      seed: ${design.${scale}.seed}
