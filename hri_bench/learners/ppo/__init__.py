"""The model-free baseline: stable-baselines3 PPO on the merge env (`hri_bench.envs`), the `ppo` learner."""

from hri_bench.learners.ppo.learner import PolicyRobot, PPOLearner, PPOSettings

__all__ = ["PPOLearner", "PPOSettings", "PolicyRobot"]
