# @package _global_
# Powered follow-up of the transfer sweep (issue 15): three of Finding 7's "keeps its performance" rows are
# inconclusive at 5 seeds x 50 episodes, and for each the power helper (`python -m analysis.power --scale paper`,
# the verdict table's last column) asks for more test episodes at the same 5 seeds rather than more seeds:
#   mb_i, blindspot_protective (trained on default) ≈ mb_i on default     5 seeds x 102 episodes
#   tom, lane_prediction (trained on default) ≈ tom on default            5 seeds x 194 episodes
#   tom, blindspot_protective (trained on default) ≈ tom on default       5 seeds x 1310 episodes
# tom on the default human thus runs here at two sizes; each row reads its own (Comparison.follow_up_episodes).
# This sweep re-runs both arms of each row with that many test episodes: the test starts are one fixed sequence
# (Scenario.test_starts), so the first 50 are the transfer sweep's. The models have the transfer sweep's configs
# and seeds; a machine whose cache lacks them trains them again, and a network trained on another machine
# differs by rounding (benchmarks/results/cross_machine.txt), so both arms of a row run here, on one machine, and
# analysis/verdicts.py decides the row from this sweep alone once it holds both arms (Comparison.follow_up).
# Three commands, one per row (a basic sweeper runs one cartesian product):
#   python -m hri_bench -m +sweep=transfer_episodes [scale=paper]
#   python -m hri_bench -m +sweep=transfer_episodes [scale=paper] learner=tom human=lane_prediction,default n_test_episodes=194
#   python -m hri_bench -m +sweep=transfer_episodes [scale=paper] learner=tom human=blindspot_protective,default n_test_episodes=1310
defaults:
  - /scale: smoke
  - /human@train_human: default
design:
  smoke:
    n_samples: "50"
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: "2000"
    n_test_episodes: "102"
    seed: range(5)
hydra:
  sweeper:
    params:
      human: blindspot_protective,default
      learner: mb_i
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
      seed: ${design.${scale}.seed}
