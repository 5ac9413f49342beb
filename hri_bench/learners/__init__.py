"""Learners: each turns data from a human into a robot policy (registered by name)."""
