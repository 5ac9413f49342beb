# @package _global_
# Powered follow-up of simmods (issue 15) with more seeds: Finding 6's "the black box does not surpass ToM" against
# the nonisotropic human (tom ≥ mb_i − 2 at n = 2000) is inconclusive at 5 seeds x 50 episodes, and the power helper
# (`python -m analysis.power --scale paper`, the verdict table's last column) asks for 98 seeds at 50 episodes.
# Seeds 0-4 are simmods' trials (same config, same trial hash: resume reuses them, from the store or the export);
# the seed is listed before the learner, so that each seed's two arms run next to each other and a stopped run
# leaves whole pairs but one. analysis/verdicts.py decides the row from this sweep alone once it holds both arms at
# all 98 seeds (Comparison.follow_up_seeds): a partial run can be exported, and continued, without being looked at.
#   python -m hri_bench -m +sweep=simmods_seeds [scale=paper]
defaults:
  - /scale: smoke
blind: true   # its lines name each trial and its wall time, not its results: not looked at until complete
design:
  smoke:
    n_samples: "50"
    seed: "0"
  paper:
    n_samples: "2000"
    seed: range(98)
hydra:
  sweeper:
    params:
      human: nonisotropic
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
      learner: mb_i,tom
