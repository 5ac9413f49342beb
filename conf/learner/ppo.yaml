# Model-free baseline (paper, "Model-Free Learning"): stable-baselines3 PPO with default hyperparameters on
# the gymnasium env hri_bench/Merge-v0 (hri_bench/envs/), evaluated with the policy's mean action.
# Budget: n_samples env steps (executed interaction steps, the shared x-axis); see hri_bench/learners/ppo/learner.py.
name: ppo
policy: MlpPolicy
n_envs: 32               # sub-envs of the batched vec env (one best-response solve for all of them per step)
rollout_steps: 2048      # env steps per PPO update over all sub-envs: SB3's default n_steps (2048) with one env;
                         # each sub-env runs n_steps = rollout_steps / n_envs. Budgets are used in whole rollouts.
ppo: {}                  # keyword overrides of SB3's PPO defaults (lr 3e-4, batch 64, 10 epochs, gamma 0.99, ...)
checkpoints: [1000, 2000, 5000, 10000, 20000, 50000, 100000, 200000, 500000, 1000000]
                         # budgets whose models a longer run caches on its way (each rounded down to whole
                         # rollouts like a trial's own budget); not part of the model's cache key
env:
  catastrophe_penalty: 1000.0  # minus the reward of a step that ends in a collision or off the road (then the episode ends)
  position_scale: 0.13         # observation positions in lane widths
  action_scale: [1.0, 1.0]     # (a, omega) per unit action: the control bounds a_max, w_max of the features
