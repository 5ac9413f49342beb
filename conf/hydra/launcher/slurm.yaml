# SLURM through hydra-submitit-launcher (`pip install 'hri_bench[slurm]'`): one single-core job per trial.
#   python -m hri_bench -m +sweep=s0 scale=paper hydra/launcher=slurm hydra.launcher.partition=<name>
# Use a tracking server the nodes reach (tracking.uri=http://...) or an sqlite file on a shared file system.
defaults:
  - submitit_slurm
  - _self_
cpus_per_task: 1
tasks_per_node: 1
mem_gb: 4
timeout_min: 240          # a paper-scale oracle/tom trial (50 test episodes) runs ~10 min on one core
array_parallelism: 256
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
