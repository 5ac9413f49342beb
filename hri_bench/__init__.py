"""hri_bench."""
