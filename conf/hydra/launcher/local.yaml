# The default -m launcher: hydra-joblib-launcher on this machine, one worker process per core (each job
# sets torch_threads torch threads first), and joblib's "Done k out of N" progress lines on stderr. Our
# subclass records a failed or killed trial instead of raising it (one report line per trial at the end).
defaults:
  - joblib
  - _self_
_target_: hydra_plugins.hri_bench_launchers.local_launcher.JoblibTrialLauncher
n_jobs: -1
verbose: 11     # > 10: a line for every finished trial
