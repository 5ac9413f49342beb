# @package _global_
# Powered follow-up of ablation_starts (issue 15) with more of both, planned before it is run: row S "(Finding 4
# with a single warm start) MB-I gets up to the ToM performance" (mb_i ≈ tom at n = 2000, one warm start) is
# inconclusive at 5 seeds x 50 episodes, and neither more seeds alone nor more test episodes alone reach 80% power
# within the power helper's bounds (`python -m analysis.power --scale paper`, the verdict table's last column); its
# cheapest design with more of both is 53 seeds x 187 test episodes (~6.3 trial-hours by the helper, which ran
# 0.62x high on simmods_bounded: an mb_i trial is mostly fitting, collecting data and training, ~230 s of its ~260
# at 50 episodes, which more test episodes do not grow). 187 episodes make seeds 0-4 new trials too (the first 50 test starts are ablation_starts'). Seed
# outermost, so that each seed's two arms run next to each other and a stopped run leaves whole pairs but one;
# analysis/verdicts.py decides the row from this sweep alone once it holds both arms at all 53 seeds
# (Comparison.follow_up_seeds), so a partial run can be exported and continued without being looked at.
# Complete: 106 trials, 5.67 trial-hours over two commands (sweeps/README.md).
#   python -m hri_bench -m +sweep=ablation_starts_mb_i [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_samples: "50"
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: "2000"
    n_test_episodes: "187"
    seed: range(53)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: default
      planner.starts: "[warm]"
      n_samples: ${design.${scale}.n_samples}
      learner: mb_i,tom
      n_test_episodes: ${design.${scale}.n_test_episodes}
