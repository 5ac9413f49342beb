# @package _global_
# Ablation "planner starts" (issue 15): the single warm start (the closest to the paper's one quasi-Newton run)
# against conf/'s warm + steer-left starts. The paper explains Finding 1 by a black box whose near-zero plan
# gradients let the human pass; a planner that always also tries a steer-left start can hide that. The
# warm+left arm of each learner is s0's own trials (same seeds, same test episodes), so this sweep runs only the
# single-start arm; analysis/verdicts.py pairs the two by seed and episode.
#   python -m hri_bench -m +sweep=ablation_starts [scale=paper]
# Sizes: the two ends of s0's curve. mb_on and mb_i (whose data collection plans too) follow at paper scale
# when there is time for them: `learner=mb_on,mb_i` on the command line.
defaults:
  - /scale: smoke
design:
  smoke:
    learner: mb_off,tom
    n_samples: 50,0
    seed: "0"
  paper:
    learner: mb_off,tom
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
