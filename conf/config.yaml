# One trial = one (scenario, human, learner, n_samples, seed). `python -m hri_bench -m a=x,y` sweeps.
defaults:
  - scenario: merge
  - human: default
  - learner: oracle
  - planner: nested
  - data: default
  - override hydra/launcher: local    # -m runs trials in parallel: joblib, one worker per core (conf/hydra/launcher/)
  - _self_

n_samples: 0             # executed interaction time steps of data the learner may use (the shared x-axis)
seed: 0
n_test_episodes: 50      # fixed test episodes (the harder subset), identical for every trial
torch_threads: ${oc.decode:${oc.env:SLURM_CPUS_PER_TASK,1}}   # torch.set_num_threads, first thing in every job:
                         # a Slurm job's CPUs (cpus_per_task), else 1
progress: false          # tqdm bars over collection, training and episode steps (single runs; sweeps print joblib's lines)
blind: false             # true: a trial's printed line (run or skipped) has no results (a run's: its wall time), so
                         # that a follow-up decided only once complete is not looked at early; MLflow and the export keep them
resume: true             # in a -m sweep, skip a trial whose hash (hri_bench/resume.py) matches a FINISHED run
resume_export: ${oc.env:HRI_BENCH_RESULTS,results}   # ...or a trial of this committed export (<repo>/results/,
                         # analysis/export.py): a sweep continues on a new machine; null: the store only
train_human: null        # transfer: the human config the model was trained against (null: the trial's `human`)
cache_dir: .hri_cache    # datasets and trained models by config hash (relative to the launch dir); null: off
tracking:
  uri: null              # null: sqlite:///<launch dir>/mlflow.db (or $MLFLOW_TRACKING_URI)
  experiment: hri_bench
  plot_episodes: 6       # test episodes drawn in the trajectory plot artifact
  parent_run: null       # the sweep's parent run id: set for every job of a -m sweep (hri_bench/callbacks.py)

hydra:
  searchpath:              # sweeps/ (one multirun config per figure): `-m +sweep=s0 [scale=paper]`
    - file://${oc.env:HRI_BENCH_SWEEPS,sweeps}   # __main__ sets the variable to <repo>/sweeps
  help:
    footer: |-
      Figure sweeps (sweeps/README.md): python -m hri_bench -m +sweep=NAME [scale=smoke|paper]
        NAME: s0, s0_ppo, s0_unbounded, simmods, aggressive, transfer;  all figures: python -m analysis

      Powered by Hydra (https://hydra.cc)
      Use --hydra-help to view Hydra specific help
  callbacks:
    mlflow_sweep:
      _target_: hri_bench.callbacks.MlflowSweepCallback
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [tracking.uri, tracking.experiment, tracking.parent_run]   # paths and names, not trial settings
