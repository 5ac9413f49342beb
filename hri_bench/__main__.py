"""`python -m hri_bench [overrides]`: one trial; `-m` sweeps trials in parallel (joblib launcher).

Examples:
    python -m hri_bench learner=constant_velocity seed=3
    python -m hri_bench -m learner=oracle,constant_velocity seed=0,1
    python -m hri_bench -m +sweep=s0 scale=paper      # a figure's sweep (sweeps/sweep/s0.yaml)
    python -m hri_bench --cfg job                     # print the composed config

A single run checks everything it can before any work (config values, the world, planner and learner,
cache_dir, the MLflow store) and stops on a bad one with one line `hri_bench: error: ...` and exit code 2;
a trial that fails later ends its run FAILED and exits 1 with one line (HYDRA_FULL_ERROR=1 shows the
traceback); SIGTERM/SIGINT end its run KILLED (exit 143/130).

In a sweep every trial is a child run of the sweep's parent run (hri_bench/callbacks.py). With
`resume=true` (the default) a trial whose hash (hri_bench/resume.py) matches a FINISHED run, or a trial
of the committed export (`resume_export`, results/), is skipped and returns that run's test reward, so
re-running an interrupted sweep runs only the missing, failed and killed trials. A trial that raises (a bad
value included) is a FAILED run with its error; the others go on.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, NoReturn

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from hri_bench.outcomes import SWEEP, shown
from hri_bench.signals import Stopped, TrialStopped, stop_on_signals

ROOT = Path(__file__).resolve().parent.parent
CONF = str(ROOT / "conf")
os.environ.setdefault("HRI_BENCH_SWEEPS", str(ROOT / "sweeps"))  # conf/config.yaml's hydra.searchpath
os.environ.setdefault("HRI_BENCH_RESULTS", str(ROOT / "results"))  # conf/config.yaml's resume_export
# What a bad config value raises while the world, planner and learner are built (before any work).
CONFIG_ERRORS = (ValueError, KeyError, TypeError, AttributeError, IndexError)
FULL_ERROR = os.environ.get("HYDRA_FULL_ERROR") == "1"  # set by the user: tracebacks instead of one line


def _fail(message: str, code: int) -> NoReturn:
    """End a single run with one line on stderr."""
    print(f"hri_bench: error: {message}", file=sys.stderr, flush=True)
    sys.exit(code)


def _message(e: BaseException) -> str:
    """An error's text as one line (a KeyError's repr quotes dropped)."""
    text = e.args[0] if isinstance(e, KeyError) and e.args else str(e)
    return " ".join(str(text).split()) or type(e).__name__


def _tags(resolved: dict[str, Any], key: str) -> dict[str, str]:
    """Run tags: the readable identity of a trial, its hash, its sweep and its command-line overrides."""
    hc = HydraConfig.get()
    train = resolved.get("train_human") or resolved["human"]
    tags = {"trial_hash": key, "learner": resolved["learner"]["name"], "human": resolved["human"]["name"],
            "train_human": train["name"], "n_samples": str(resolved["n_samples"]), "seed": str(resolved["seed"]),
            "scenario": resolved["scenario"]["name"], "overrides": shown(hc.overrides.task)}
    sweep = hc.runtime.choices.get("sweep")
    if sweep:
        tags.update(sweep=sweep, scale=str(resolved.get("scale")))
    return tags


def _set_threads(n: Any) -> None:
    """torch threads first thing in a job (joblib workers may set many); a bad value is left to validation."""
    import torch

    if isinstance(n, int) and not isinstance(n, bool) and n >= 1:
        torch.set_num_threads(n)


@hydra.main(config_path=CONF, config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Run one trial (or skip it when a sweep resumes), log it to MLflow, print and return its mean test reward."""
    from hri_bench.resume import trial_config

    sweeping = HydraConfig.get().mode == RunMode.MULTIRUN
    try:
        resolved = trial_config(OmegaConf.to_container(cfg, resolve=True))
    except Exception as e:  # noqa: BLE001 - e.g. an interpolation that cannot be resolved
        if sweeping:
            raise
        _fail(_message(e), 2)
    _set_threads(resolved.get("torch_threads"))
    return sweep_trial(resolved) if sweeping else single_trial(resolved)


def single_trial(resolved: dict[str, Any]) -> float:
    """Every check before any work (exit 2 with one line), then the trial as one MLflow run."""
    from hri_bench.trial import build_setup
    from hri_bench.validation import ConfigError, check_cache_dir

    try:
        setup = build_setup(resolved)  # checks the config once (TrialSettings), then builds the world
        check_cache_dir(resolved["cache_dir"])
    except CONFIG_ERRORS as e:
        _fail(_message(e), 2)
    from hri_bench import tracking  # mlflow imports in ~2 s: only once the config is known to be good
    from hri_bench.trial import run_trial

    uri, experiment = tracking.tracking_uri(resolved["tracking"]["uri"]), resolved["tracking"]["experiment"]
    try:
        tracking.check_store(uri)
    except ConfigError as e:
        _fail(str(e), 2)
    name, shown_name, key = _names(resolved)
    try:
        with stop_on_signals(), tracking.trial_run(uri, experiment, shown_name, _tags(resolved, key),
                                                   resolved["tracking"].get("parent_run")) as log:
            log.params(tracking.flatten(resolved))
            log.text(OmegaConf.to_yaml(OmegaConf.create(resolved)), "config.yaml")
            result = run_trial(resolved, log, setup)
    except Stopped as e:
        _fail(f"{name}: {e}; its run is marked KILLED", e.exit_code)
    except Exception as e:  # noqa: BLE001 - the run is already marked FAILED with the error
        if FULL_ERROR:
            raise
        _fail(f"{name}: {type(e).__name__}: {_message(e)}", 1)
    return _summary(shown_name, result.summary, bool(resolved.get("blind")))


def sweep_trial(resolved: dict[str, Any]) -> float:
    """One trial of a sweep: skipped if finished before, else a child run; a bad value fails only this trial."""
    from hri_bench import tracking
    from hri_bench.resume import exported_trials
    from hri_bench.trial import build_setup, run_trial
    from hri_bench.validation import check_cache_dir

    resolved["progress"] = False  # parallel workers' bars would interleave; joblib prints Done k of N
    track = resolved["tracking"]
    uri, experiment, parent = tracking.tracking_uri(track["uri"]), track["experiment"], track.get("parent_run")
    name, shown_name, key = _names(resolved)
    blind = bool(resolved.get("blind"))
    if resolved.get("resume", True):
        done = tracking.find_finished(uri, experiment, key)
        if done is not None:
            tracking.note_trial(uri, parent, key, done.run_id)
            reward = done.metrics.get("test_reward", float("nan"))
            print(f"{shown_name}: already finished in run {done.run_id}, skipped{_reward(reward, blind)}")
            return _returned(reward, blind)
        exported = exported_trials(resolved.get("resume_export")).get(key)
        if exported is not None:  # finished on another machine: its results are committed files
            tracking.note_exported(uri, parent, key, f"{exported.where}:{exported.run_id}")
            print(f"{shown_name}: already finished (run {exported.run_id} in {exported.where}), skipped"
                  f"{_reward(exported.test_reward, blind)}")
            return _returned(exported.test_reward, blind)
    try:
        with stop_on_signals(), tracking.trial_run(uri, experiment, shown_name, _tags(resolved, key), parent) as log:
            tracking.note_trial(uri, parent, key, log.run_id)
            log.params(tracking.flatten(resolved))
            log.text(OmegaConf.to_yaml(OmegaConf.create(resolved)), "config.yaml")
            setup = build_setup(resolved)  # in a sweep a bad value fails its own trial, recorded as a FAILED run
            check_cache_dir(resolved["cache_dir"])
            result = run_trial(resolved, log, setup)
    except Stopped as e:  # the run is KILLED
        if SWEEP.launching:  # the trial ran in the launching process (one job at a time): the signal stops the sweep
            raise
        raise TrialStopped(f"{name}: {e}") from None  # a worker's: an Exception, which the launcher records
    return _summary(shown_name, result.summary, blind)


def _names(resolved: dict[str, Any]) -> tuple[str, str, str]:
    """(name, shown_name, hash) of a trial: its run name in messages, that name followed by the command line's
    variant overrides (MLflow's run name, cut to MLflow's 250 characters), and the trial hash resume looks up."""
    from hri_bench.resume import trial_hash, variant
    from hri_bench.trial import run_name

    shown_name = run_name(resolved, variant(HydraConfig.get().overrides.task))[:250]
    return run_name(resolved), shown_name, trial_hash(resolved)


def _summary(name: str, s: dict[str, float], blind: bool = False) -> float:
    """Print a finished trial's line (`blind`: its wall time only) and return its test reward (`_returned`)."""
    outcome = "" if blind else (f" test_reward {s['test_reward']:.3f} merge_front {s['merge_front_rate']:.2f} "
                                f"collisions {int(s['collisions'])} offroad {int(s['offroad'])}")
    print(f"{name}:{outcome} wall {s['wall_time']:.1f}s")
    return _returned(s["test_reward"], blind)


def _returned(reward: float, blind: bool) -> float:
    """What a trial returns to Hydra's launcher: its test reward, NaN when `blind` (the submitit launcher keeps
    each job's return value in a result pickle beside its logs, where a blind follow-up must not show it)."""
    return float("nan") if blind else reward


def _reward(reward: float, blind: bool) -> str:
    """A skipped trial's test reward for its line; nothing when `blind`."""
    return "" if blind else f" (test_reward {reward:.3f})"


def _hydra_line(e: BaseException) -> str:
    """Hydra's and OmegaConf's multi-line composition errors as one line (a listing of options comma-joined)."""
    out: list[str] = []
    for line in str(e).splitlines():
        if line.startswith("Config search path"):  # what Hydra searched: not the error
            break
        if not line.strip() or line.strip().startswith(("full_key:", "object_type=", "reference_type=")):
            continue
        listing = line.startswith(("\t", " ")) and out and out[-1].endswith((":", ","))
        out.append(("" if listing and out[-1].endswith(":") else "") + line.strip() + ("," if listing else ""))
    text = " ".join(out).rstrip(",") or type(e).__name__
    cause = e.__cause__
    if cause is not None and str(cause).strip() and str(cause).strip() not in text:  # Hydra's own reports print it too
        text += ": " + _hydra_line(cause)
    return text


def cli() -> None:
    """The command. Hydra's own errors (an unknown option, a bad override) become one line too (exit 2;
    HYDRA_FULL_ERROR=1 shows the traceback); a sweep stopped by SIGTERM/SIGINT ends with one line."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    full = os.environ.get("HYDRA_FULL_ERROR") == "1"
    os.environ["HYDRA_FULL_ERROR"] = "1"  # Hydra then raises its errors here instead of printing them
    try:
        main()
    except Stopped as e:
        print(f"hri_bench: error: sweep {e}", file=sys.stderr, flush=True)
        sys.exit(e.exit_code)
    except (HydraException, OmegaConfBaseException, ValueError) as e:  # composing the config failed
        if full:
            raise
        _fail(_hydra_line(e), 2)
    finally:
        if not full:
            os.environ.pop("HYDRA_FULL_ERROR", None)


if __name__ == "__main__":
    cli()
