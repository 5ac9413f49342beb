# @package _global_
# Powered follow-up of the transfer sweep (issue 15) with more test episodes, planned before it is run: Finding 7's
# "trained on the original human, ToM does better against this one" for the panicking human (tom n = 2000 > mb_i
# n = 2000, both trained on the default human, tested against panicking) is inconclusive at 5 seeds x 50 episodes,
# and the power helper asks for 5551 test episodes at the pilot's 5 seeds (~20 trial-hours; more seeds alone cannot
# reach 80%: `python -m analysis.power --scale paper --inconclusive --max-seeds 5000 --max-episodes 50000`,
# results/paper/power_plans_inconclusive.txt). 5551 episodes make all ten trials new (the first 50 test starts
# are transfer's); each plans its 5551 episodes as one batch, far more than any trial so far (1522). The models
# are the s0 ones of each seed (data and training against train_human, the default human), trained here where the
# cache lacks them. Seed outermost, so that each seed's two arms run next to each other; analysis/verdicts.py
# decides the row from this sweep alone once it holds both arms at every seed the row pairs (Results.followed_up).
#   python -m hri_bench -m +sweep=transfer_panicking_episodes [scale=paper]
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
    n_test_episodes: "5551"
    seed: range(5)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: panicking
      learner: tom,mb_i
      n_samples: ${design.${scale}.n_samples}
      n_test_episodes: ${design.${scale}.n_test_episodes}
