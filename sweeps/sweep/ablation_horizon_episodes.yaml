# @package _global_
# Powered follow-up of ablation_horizon (issue 15): row H "a 10-step planner helps the true model" (the oracle at
# planner.horizon 10 against 5, aggressive human) is inconclusive on the 50 test episodes, and the power helper
# (`python -m analysis.power --scale paper`, the verdict table's last column) asks for 603 test episodes. Both arms
# are the oracle, which uses no data and no randomness, so one trial per horizon (seed 0) is the whole row and
# more seeds would add nothing. The test starts are one fixed sequence (Scenario.test_starts): the first 50 are
# ablation_horizon's. As there, the simulated human plans over the robot's horizon (human.horizon =
# planner.horizon). analysis/verdicts.py decides the row from this sweep alone once it holds both arms
# (Comparison.follow_up).
#   python -m hri_bench -m +sweep=ablation_horizon_episodes [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_test_episodes: "6"
  paper:
    n_test_episodes: "603"
human:
  horizon: ${planner.horizon}
hydra:
  sweeper:
    params:
      human: aggressive
      planner.horizon: 10,5
      learner: oracle
      n_samples: "0"
      seed: "0"
      n_test_episodes: ${design.${scale}.n_test_episodes}
