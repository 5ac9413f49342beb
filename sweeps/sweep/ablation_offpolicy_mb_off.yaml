# @package _global_
# Powered follow-up of ablation_offpolicy (issue 15) with more of both, planned before it is run: row O's "with mild
# off-policy data MB-OFF fails to improve (Finding 3)" (mb_off n = 2000 on the mild data ≈ mb_off n = 0) is
# inconclusive at 11 seeds x 50 episodes, and its cheapest design with more of both is 254 seeds x 155 test episodes
# (~12 trial-hours by `python -m analysis.power --scale paper --max-seeds 5000 --max-episodes 50000`,
# results/paper/power_plans.txt). It runs at s0_mb_off's 254 seeds x 157 episodes, whose n = 0 trials are this row's
# other arm (n = 0 has no off-policy data, so the mild distribution does not apply to it): this sweep runs only the
# mild arm. Blind, and decided only once both sweeps hold all 254 seeds (Comparison.follow_up_seeds).
#   python -m hri_bench -m +sweep=ablation_offpolicy_mb_off [scale=paper]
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
    n_test_episodes: "157"
    seed: range(254)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: default
      data.off_policy.relative_y: "[-0.3,0.0]"
      n_samples: ${design.${scale}.n_samples}
      learner: mb_off
      n_test_episodes: ${design.${scale}.n_test_episodes}
