# The default -m launcher: hydra-joblib-launcher on this machine, one worker process per core (each job
# sets torch_threads torch threads first), and joblib's "Done k out of N" progress lines on stderr.
defaults:
  - joblib
  - _self_
n_jobs: -1
verbose: 11     # > 10: a line for every finished trial
