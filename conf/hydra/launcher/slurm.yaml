# SLURM through hydra-submitit-launcher (from a checkout: `pip install -e '.[slurm]'`): one array job per
# sweep, one single-core task per trial, named hri_bench. Our subclass waits for every task and reports
# each trial as finished, failed or killed (a cancelled task costs only its own trial).
#   python -m hri_bench -m +sweep=s0 scale=paper hydra/launcher=slurm hydra.launcher.partition=<name> \
#       tracking.uri=http://<server>:5000 cache_dir=/shared/hri_cache
# On a cluster use an MLflow tracking server that every node reaches (`mlflow server --backend-store-uri ...
# --artifacts-destination ...`, README "Running on a cluster"), not a shared sqlite file (SQLite's locking is
# unreliable on network file systems). Keep cache_dir and the launch directory (hydra.sweep.dir, where
# submitit keeps its job files) on a file system every node shares, and keep the launching process alive
# until the sweep ends (or submit it as a job of its own): it collects the results and ends the parent run.
defaults:
  - submitit_slurm
  - _self_
_target_: hydra_plugins.hri_bench_launchers.slurm_launcher.SlurmTrialLauncher
name: hri_bench           # the jobs' name in squeue/sacct
cpus_per_task: 1          # torch_threads follows it (SLURM_CPUS_PER_TASK)
tasks_per_node: 1
mem_gb: 4
timeout_min: 240          # a paper-scale oracle/tom trial (50 test episodes) runs ~10 min on one core
array_parallelism: 256
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
