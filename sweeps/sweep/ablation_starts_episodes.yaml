# @package _global_
# Powered follow-up of ablation_starts (issue 15): with the single warm start ToM improves from n = 0 to 2000
# (the paper's Finding 2 shape, row "S (Finding 2 with a single warm start)"), +7.27 at p = 0.071 over 5 seeds x
# 50 episodes; the power helper (`python -m analysis.power --scale paper`, the verdict table's last column) asks
# for 1522 test episodes at the same 5 seeds. This sweep re-runs both arms with that many, on one machine (the
# first 50 test starts are ablation_starts'), seed outermost so that a stopped run leaves whole seed pairs;
# analysis/verdicts.py decides the row from it alone once it holds both arms at all 5 seeds.
#   python -m hri_bench -m +sweep=ablation_starts_episodes [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: 50,0
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: 2000,0
    n_test_episodes: "1522"
    seed: range(5)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: default
      planner.starts: "[warm]"
      learner: tom
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
