# One trial = one (scenario, human, learner, n_samples, seed). `python -m hri_bench -m a=x,y` sweeps.
defaults:
  - scenario: merge
  - human: default
  - learner: oracle
  - planner: nested
  - data: default
  - override hydra/launcher: joblib   # -m runs trials in parallel: joblib's n_jobs=-1, one worker per core
  - _self_

n_samples: 0             # executed interaction time steps of data the learner may use (the shared x-axis)
seed: 0
n_test_episodes: 50      # fixed test episodes (the harder subset), identical for every trial
torch_threads: 1         # torch.set_num_threads, first thing in every job
progress: false          # tqdm bars over collection, training and episode steps
cache_dir: .hri_cache    # datasets and trained models by config hash (relative to the launch dir); null: off
tracking:
  uri: null              # null: sqlite:///<launch dir>/mlflow.db (or $MLFLOW_TRACKING_URI)
  experiment: hri_bench
  plot_episodes: 6       # test episodes drawn in the trajectory plot artifact

hydra:
  callbacks:
    mlflow_sweep:
      _target_: hri_bench.callbacks.MlflowSweepCallback
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    chdir: false
