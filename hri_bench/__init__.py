"""hri_bench."""

import hri_bench.envs  # noqa: F401  (registers the gymnasium env hri_bench/Merge-v0; cheap: no torch import)
