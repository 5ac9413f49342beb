# @package _global_
# Powered follow-up of simmods (issue 15) with more seeds, planned before it is run: Finding 6's "ToM performs better
# initially across the board" against the panicking human (tom > mb_i at n = 0) is inconclusive at 5 seeds x 50
# episodes, and the power helper asks for 1195 seeds at 50 episodes (~19 trial-hours; more test episodes alone
# cannot reach 80%: `python -m analysis.power --scale paper --inconclusive --max-seeds 5000 --max-episodes 50000`,
# results/paper/power_plans_inconclusive.txt). Seeds 0-4 are simmods' trials (same config, same trial hash:
# resume reuses them, from the store or the export). At n = 0 ToM plans with its prior reward and mb_i with the
# seed's pre-trained network, trained here where the cache lacks it. Seed outermost, so that each seed's two arms
# run next to each other and a stopped run leaves whole pairs but one; analysis/verdicts.py decides the row from
# this sweep alone once it holds both arms at all 1195 seeds (Comparison.follow_up_seeds), so a partial run can be
# exported and continued without being looked at.
#   python -m hri_bench -m +sweep=simmods_panicking [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    seed: "0"
  paper:
    seed: range(1195)
hydra:
  sweeper:
    params:
      seed: ${design.${scale}.seed}
      human: panicking
      n_samples: "0"
      learner: mb_i,tom
