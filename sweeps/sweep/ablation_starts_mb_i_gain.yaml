# @package _global_
# Powered follow-up of ablation_starts (issue 15) with more of both, planned before it is run: row S "(Finding 4
# with a single warm start) MB-I improves with data" (mb_i at n = 2000 > mb_i at n = 0, one warm start) is
# inconclusive at 5 seeds x 50 episodes; the power helper's more-seeds plan is 1179 seeds (~91 trial-hours), more
# test episodes alone cannot reach 80%, and its cheapest design with more of both is 121 seeds x 200 test
# episodes (~13 trial-hours; `python -m analysis.power --scale paper --inconclusive --max-seeds 5000
# --max-episodes 50000`, results/paper/power_plans_inconclusive.txt). 200 episodes make seeds 0-4 new trials too
# (the first 50 test starts are ablation_starts'); its n = 2000 trials are not ablation_starts_mb_i's (187
# episodes). Seed outermost, so that each seed's two arms run next to each other and a stopped run leaves whole
# pairs but one; analysis/verdicts.py decides the row from this sweep alone once it holds both arms at all 121
# seeds (Comparison.follow_up_seeds), so a partial run can be exported and continued without being looked at.
#   python -m hri_bench -m +sweep=ablation_starts_mb_i_gain [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_samples: 50,0
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: 2000,0
    n_test_episodes: "200"
    seed: range(121)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: default
      planner.starts: "[warm]"
      learner: mb_i
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
