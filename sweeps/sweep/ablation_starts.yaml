# @package _global_
# Ablation "planner starts" (issue 15): the single warm start (the closest to the paper's one quasi-Newton run)
# against conf/'s warm + steer-left starts. The paper explains Finding 1 by a black box whose near-zero plan
# gradients let the human pass; a planner that always also tries a steer-left start can hide that. The
# warm+left arm of each learner is s0's own trials (same seeds, same test episodes), so this sweep runs only the
# single-start arm; analysis/verdicts.py pairs the two by seed and episode.
#   python -m hri_bench -m +sweep=ablation_starts [scale=paper]
# Sizes: the two ends of s0's curve. At n = 0 every black box is the same pre-trained network (mb_on's and
# mb_i's trials there repeat mb_off's, cheaply); at 2000 mb_on's and mb_i's data are collected by planning
# with this single-start planner too.
defaults:
  - /scale: smoke
design:
  smoke:
    learner: mb_off,tom
    n_samples: 50,0
    seed: "0"
  paper:
    learner: mb_i,mb_on,mb_off,tom
    n_samples: 2000,0
    seed: range(5)
hydra:
  sweeper:
    params:
      human: default
      planner.starts: "[warm]"
      n_samples: ${design.${scale}.n_samples}
      learner: ${design.${scale}.learner}
      seed: ${design.${scale}.seed}
