# @package _global_
# Powered follow-up of simmods (issue 15), planned before it is run: Finding 6's "ToM performs better initially"
# against the bounded_controls human (tom > mb_i at n = 0) is inconclusive at 5 seeds x 50 episodes, and neither
# more seeds alone nor more test episodes alone reach 80% power within the power helper's bounds
# (`python -m analysis.power --scale paper`, the verdict table's last column); its cheapest design with more of
# both is 78 seeds x 329 test episodes (~7.6 trial-hours by the helper, which measured 1.6x low on simmods_seeds).
# 329 episodes make seeds 0-4 new trials too (the first 50 test starts are simmods'). Seed outermost, so that each
# seed's two arms run next to each other and a stopped run leaves whole pairs but one; analysis/verdicts.py
# decides the row from this sweep alone once it holds both arms at all 78 seeds (Comparison.follow_up_seeds), so a
# partial run can be exported and continued without being looked at. Complete (three commands, sweeps/README.md).
#   python -m hri_bench -m +sweep=simmods_bounded [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_test_episodes: "6"
    seed: "0"
  paper:
    n_test_episodes: "329"
    seed: range(78)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: bounded_controls
      n_samples: "0"
      learner: mb_i,tom
      n_test_episodes: ${design.${scale}.n_test_episodes}
