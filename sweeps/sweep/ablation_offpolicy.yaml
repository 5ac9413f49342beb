# @package _global_
# Ablation "off-policy data" (issue 15): the paper says its off-policy data show only "mild influence" of the
# robot on the human, and finds MB-OFF does not improve with them (Finding 3). conf/data's off-policy robot
# starts anywhere from 0.3 behind to 0.3 ahead of the human (data.off_policy.relative_y), so about half of our
# off-policy episodes show a robot ahead of or merging beside the human: strong influence. This sweep collects
# the off-policy data with a mild distribution, the robot only behind the human or level with it
# (relative_y in [-0.3, 0.0], our reading of "mild": the paper gives no numbers), for the two learners that
# learn from off-policy data, tom and mb_off. Their n = 0 trials have no off-policy data and are s0's; s0's
# trials at n > 0 are the wide arm (same seeds, same test episodes); analysis/verdicts.py pairs them
# (rows "O").
#   python -m hri_bench -m +sweep=ablation_offpolicy [scale=paper]
defaults:
  - /scale: smoke
design:
  smoke:
    n_samples: "50"
    seed: "0"
  paper:
    n_samples: 2000,200
    seed: range(5)
hydra:
  sweeper:
    params:
      human: default
      data.off_policy.relative_y: "[-0.3,0.0]"
      learner: mb_off,tom
      n_samples: ${design.${scale}.n_samples}
      seed: ${design.${scale}.seed}
