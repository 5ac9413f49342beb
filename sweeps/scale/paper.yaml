# @package _global_
# Paper scale: the paper's design (what is swept: each sweep file's `design.paper`); every other value as in
# conf/ (50 test episodes, multi-start planner).   python -m hri_bench -m +sweep=<name> scale=paper
scale: paper
