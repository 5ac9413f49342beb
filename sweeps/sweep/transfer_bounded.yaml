# @package _global_
# Powered follow-up of the transfer sweep (issue 15) with more of both, planned before it is run: Finding 7's
# "trained on the original human, ToM does better against this one" for bounded_controls (tom n = 2000 > mb_i
# n = 2000, both trained on the default human, tested against bounded_controls) is inconclusive at 5 seeds x 50
# episodes, and neither more seeds alone nor more test episodes alone reach 80% power (`python -m analysis.power
# --scale paper --max-seeds 5000 --max-episodes 50000`, results/paper/power_plans.txt); its cheapest design with
# more of both is 102 seeds x 226 test episodes (~14 trial-hours by the helper, which prices the pilot's trials:
# their models were trained in s0, so each new seed's training of both models comes on top). 226 episodes make
# seeds 0-4 new trials too (the first 50 test starts are transfer's). The models are the s0 ones of each seed
# (data and training against train_human, the default human), trained here where the cache lacks them. Seed
# outermost, so that a seed's two arms run next to each other and a stopped run leaves whole pairs but one;
# analysis/verdicts.py decides the row from this sweep alone once it holds both arms at all 102 seeds
# (Comparison.follow_up_seeds), so a partial run can be exported and continued without being looked at.
#   python -m hri_bench -m +sweep=transfer_bounded [scale=paper]
defaults:
  - /scale: smoke
  - /human@train_human: default
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_samples: "50"
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_samples: "2000"
    n_test_episodes: "226"
    seed: range(102)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: bounded_controls
      learner: tom,mb_i
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
