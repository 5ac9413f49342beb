# @package _global_
# Paper scale: the paper's design (what is swept: each sweep file's `design.paper`); every other value as in
# conf/ (50 test episodes, multi-start planner), but for the extra start's screen, off (below).
#   python -m hri_bench -m +sweep=<name> scale=paper
scale: paper
planner:
  extra_start_screen: null  # the study's planner: its 1400+ trials ran before the screen (conf/planner/nested.yaml)
                            # existed, so every paper-scale trial, old and new, plans the same way and keeps its hash
