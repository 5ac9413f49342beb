# @package _global_
# Smoke scale (the default of every sweep file): each figure's sweep in minutes on 2 cores, for
# `make figures`, `make demo` and the tests. What is swept (learners, humans, n_samples, seeds) is in
# each sweep file's `design.smoke`; what every smoke sweep shares is here. Results are a smoke test of
# the pipeline, not the paper's numbers.
scale: smoke
n_test_episodes: 3        # gaps 0.05, 0.125, 0.2 of the test range (paper scale: 50)
planner:
  starts: [warm]          # single-start planning: ~10x faster at small batches (README, "Planner speed")
  extra_start_screen: null  # no extra start to screen: null keeps the key out of the hashes (resume.HASH_NEUTRAL)
data:
  isolation:
    n_samples: 500        # half the pre-training data (paper scale: 1000): the black-box fits on it dominate
                          # the smoke sweeps' time (measured: `make figures` 15.8 -> see docs/RESULTS.md)
