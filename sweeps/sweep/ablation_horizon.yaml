# @package _global_
# Ablation "horizon" (issue 15): the paper explains ToM's edge against the aggressive human by the short planning
# horizon (T = 5): ToM wrongly predicts that the human slows down, which makes a locally optimal 5-step planner
# merge in front, a move that pays over the episode though not over 5 steps. If that is the mechanism, a longer
# horizon helps the planner that has the true model (the oracle) more than it helps ToM.
# Arms: planner.horizon 5 (conf/'s, the paper's) and 10. The simulated human plans over the same horizon as the
# robot (human.horizon = planner.horizon, as T is one number in the paper): with a 10-step robot plan and a
# 5-step human, predicting the human over the robot's 10 steps would need the human's closed loop (receding
# best responses) as the oracle's model, which only the closed-loop humans have (humans/closed_loop.py). So
# the 10-step world is a human that also looks 10 steps ahead; ToM's horizon assumption stays true in both.
# tom at n = 2000 (its asymptote) over 5 seeds; the oracle uses no data and no randomness, so one trial per
# horizon serves every seed (its companion command below; analysis/verdicts.py pairs it with tom's seeds on the
# test episodes, rows "H"). The horizon-5 tom trials are the aggressive sweep's n = 2000 trials (same config,
# same trial hash: either sweep's resume reuses them).
#   python -m hri_bench -m +sweep=ablation_horizon [scale=paper]
#   python -m hri_bench -m +sweep=ablation_horizon [scale=paper] learner=oracle n_samples=0 seed=0
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: "50"
    seed: "0"
  paper:
    n_samples: "2000"
    seed: range(5)
human:
  horizon: ${planner.horizon}
hydra:
  sweeper:
    params:
      human: aggressive
      planner.horizon: 10,5
      learner: tom
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
