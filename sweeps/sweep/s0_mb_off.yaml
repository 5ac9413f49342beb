# @package _global_
# Powered follow-up of s0 (issue 15) with more of both, planned before it is run: Finding 3's "MB-OFF fails to
# improve" (mb_off n = 2000 ≈ mb_off n = 0, the default, wide off-policy data) is inconclusive at 11 seeds x 50
# episodes, and neither more seeds alone nor more test episodes alone reach 80% power (`python -m analysis.power
# --scale paper --max-seeds 5000 --max-episodes 50000`, results/paper/power_plans.txt); its cheapest design with more
# of both is 254 seeds x 157 test episodes (~12 trial-hours by the helper). Its n = 0 arm is also the baseline of
# row O's "with mild off-policy data MB-OFF fails to improve", whose plan is 254 x 155: that row's mild arm runs in
# ablation_offpolicy_mb_off at the same seeds and episodes, and pairs with this sweep's n = 0 trials (one arm run
# once for two rows). 157 episodes make seeds 0-10 new trials too (the first 50 test starts are s0's). Seed
# outermost, so that each seed's arms run next to each other and a stopped run leaves whole pairs but one;
# analysis/verdicts.py decides the rows from the follow-ups alone once they hold both arms at all 254 seeds
# (Comparison.follow_up_seeds), so a partial run can be exported and continued without being looked at.
# Part-run (sweeps/README.md).
#   python -m hri_bench -m +sweep=s0_mb_off [scale=paper]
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
    n_test_episodes: "157"
    seed: range(254)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: default
      n_samples: ${design.${scale}.n_samples}
      learner: mb_off
      n_test_episodes: ${design.${scale}.n_test_episodes}
