# @package _global_
# Powered follow-up of ablation_starts (issue 15) with more seeds, planned before it is run: row S "(Finding 3 with a
# single warm start) MB-ON fails to improve" (mb_on at n = 2000 ≈ mb_on at n = 0, one warm start) is inconclusive
# at 5 seeds x 50 episodes, and the power helper asks for 209 seeds at 50 episodes (~12 trial-hours;
# `python -m analysis.power --scale paper --inconclusive --max-seeds 5000 --max-episodes 50000`,
# results/paper/power_plans_inconclusive.txt). Seeds 0-4 are ablation_starts' trials (same config, same trial
# hash: resume reuses them, from the store or the export). At n = 0 mb_on is the seed's pre-trained network, which
# is trained here where the cache lacks it (as the other black boxes' n = 0 trials, it is the same network as
# theirs). The seed is listed before the sample size, so that each seed's two arms run next to each other and a
# stopped run leaves whole pairs but one; analysis/verdicts.py decides the row from this sweep alone once it holds
# both arms at all 209 seeds (Comparison.follow_up_seeds), so a partial run can be exported and continued without
# being looked at.
#   python -m hri_bench -m +sweep=ablation_starts_mb_on [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_samples: 50,0
    seed: "0"
  paper:
    n_samples: 2000,0
    seed: range(209)
hydra:
  sweeper:
    params:
      human: default
      planner.starts: "[warm]"
      learner: mb_on
      seed: ${design.${scale}.seed}
      n_samples: ${design.${scale}.n_samples}
