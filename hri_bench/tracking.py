"""MLflow logging of trials and sweeps. The only module that imports mlflow.

The store is a local sqlite database with an absolute path (default ``<launch dir>/mlflow.db``; MLflow
3's file store refuses to run), or a tracking server (``http://...``, for clusters). `check_store` fails in
seconds, with one line, on a store that cannot be used; MLflow's own HTTP retries are bounded below (about
half a minute of back-off) unless the environment sets them. A sweep gets one parent run, created in the
launching process before workers start; each trial's config carries its id (``tracking.parent_run``).
A trial stopped by SIGTERM/SIGINT ends KILLED, tagged ``hri_bench.stop_reason``; one that raises, FAILED.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import sqlite3
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator, Mapping
from contextlib import closing, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

os.environ.setdefault("MLFLOW_DISABLE_TELEMETRY", "true")
os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # analysis downloads many small artifacts
# Bounded retries against a tracking server: 5 retries, back-off 1 + 2 + 4 + 8 + 16 s, 60 s per request
# (MLflow's defaults, 7 retries at factor 2 and 120 s, keep a trial waiting for many minutes).
for _key, _value in (("MLFLOW_HTTP_REQUEST_MAX_RETRIES", "5"), ("MLFLOW_HTTP_REQUEST_BACKOFF_FACTOR", "1"),
                     ("MLFLOW_HTTP_REQUEST_TIMEOUT", "60")):
    os.environ.setdefault(_key, _value)

import mlflow  # noqa: E402
from mlflow.entities import Metric, Param, Run, RunTag  # noqa: E402
from mlflow.tracking import MlflowClient  # noqa: E402

from hri_bench import signals  # noqa: E402
from hri_bench.validation import ConfigError, check_writable_dir  # noqa: E402

if TYPE_CHECKING:
    import pandas as pd

# MLflow logs a failing database call with its whole traceback; the error reaches us and we report it in one line.
logging.getLogger("mlflow.store.db.utils").setLevel(logging.CRITICAL)

STOP_TAG = "hri_bench.stop_reason"  # the signal that stopped a KILLED run (or sweep)
# MLflow's own declaration of what an experiment holds (read by some MLflow UI versions; 3.18's UI follows
# its sidebar toggle instead, see README "Browsing runs").
KIND_TAG, KIND = "mlflow.experimentKind", "custom_model_development"
SERVER_TIMEOUT = float(os.environ.get("HRI_BENCH_TRACKING_TIMEOUT", "10"))  # s, the reachability probe


def tracking_uri(uri: str | None) -> str:
    """The store URI: the configured one, else $MLFLOW_TRACKING_URI, else sqlite:///<cwd>/mlflow.db."""
    uri = uri or os.environ.get("MLFLOW_TRACKING_URI")
    if not uri:
        return f"sqlite:///{Path.cwd().resolve() / 'mlflow.db'}"
    if uri.startswith("sqlite:///") and not uri.startswith("sqlite:////"):
        return f"sqlite:///{Path(uri[len('sqlite:///'):]).resolve()}"
    return uri


@contextmanager
def _creation_lock(uri: str) -> Iterator[None]:
    """Hold an exclusive lock on a sqlite store's directory while the store or an experiment may be created.

    Two commands started at once on a new database would both run MLflow's schema migrations on it (one fails:
    'table _alembic_tmp_metrics already exists') or both create the experiment; under the lock the second finds
    them made. flock on the directory leaves no file behind; a tracking server needs no lock.
    """
    if not uri.startswith("sqlite:///") or not Path(uri[len("sqlite:///"):]).parent.is_dir():
        yield
        return
    fd = os.open(Path(uri[len("sqlite:///"):]).parent, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:  # a file system without flock (some network mounts): go on unlocked, as before
            pass
        yield
    finally:
        os.close(fd)  # releases the lock


def ensure_experiment(uri: str, experiment: str) -> str:
    """Create the database and experiment if missing (once, before parallel workers); returns its id."""
    mlflow.set_tracking_uri(uri)
    artifacts = None
    if uri.startswith("sqlite:///"):  # artifacts beside the database, not in ./mlruns (a file-store name)
        artifacts = (Path(uri[len("sqlite:///"):]).parent / "mlartifacts").as_uri()
    with _creation_lock(uri):  # another command may be making the database or the experiment
        exp = mlflow.get_experiment_by_name(experiment)
        if exp:
            return exp.experiment_id
        return mlflow.create_experiment(experiment, artifact_location=artifacts, tags={KIND_TAG: KIND})


def runs_url(uri: str, experiment: str, ui: str = "http://127.0.0.1:5000") -> str:
    """The MLflow UI's page of an experiment's training runs (3.18 opens an experiment on its GenAI traces view
    unless the URL asks for the machine-learning one); the experiment list if it does not exist yet."""
    exp = MlflowClient(uri).get_experiment_by_name(experiment)
    where = f"experiments/{exp.experiment_id}/runs" if exp else "experiments"
    return f"{ui.rstrip('/')}/#/{where}?workflowType=machine_learning"


def check_store(uri: str) -> None:
    """Raise ConfigError (one line naming tracking.uri) unless the store answers and can be written.

    A server is probed once, without retries, at /health; a sqlite file must be a writable database (or
    creatable); then MLflow itself opens the store (creating a new database's tables).
    """
    where = f"tracking.uri {uri}"
    if uri.startswith(("http://", "https://")):
        try:
            with urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=SERVER_TIMEOUT) as r:
                r.read(100)
        except urllib.error.HTTPError as e:
            raise ConfigError(f"{where}: the server answers HTTP {e.code} at /health (not an MLflow tracking "
                              "server?)") from None
        except (urllib.error.URLError, OSError) as e:
            reason = getattr(e, "reason", e)
            raise ConfigError(f"{where}: no MLflow tracking server answers ({reason})") from None
    elif uri.startswith("sqlite:///"):
        _check_sqlite(Path(uri[len("sqlite:///"):]), where)
    try:
        with _creation_lock(uri):  # a new database's tables are made here, by one command at a time
            MlflowClient(uri).search_experiments(max_results=1)
    except Exception as e:  # noqa: BLE001 - whatever MLflow or its database driver raises, as one line
        raise ConfigError(f"{where}: {_first_line(e)}") from None


def _check_sqlite(path: Path, where: str) -> None:
    if path.is_dir():
        raise ConfigError(f"{where}: {path} is a directory, not a database file")
    if not path.exists():
        check_writable_dir(path.parent, where)
        return
    try:
        with closing(sqlite3.connect(f"file:{path}?mode=rw", uri=True, timeout=30, isolation_level=None)) as db:
            db.execute("BEGIN IMMEDIATE")  # a write, rolled back: fails on a read-only or non-database file
            db.execute("CREATE TABLE hri_bench_write_probe (x)")
            db.execute("ROLLBACK")
    except sqlite3.Error as e:
        raise ConfigError(f"{where}: {e}") from None


def _first_line(e: BaseException) -> str:
    """An exception as one line: its type and the first line of its message."""
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0][:300] if text else ''}"


def flatten(cfg: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """Nested config -> {"a.b.c": "value"} for MLflow params."""
    out: dict[str, str] = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = json.dumps(v) if isinstance(v, list | tuple) else str(v)
    return out


def start_parent(uri: str, experiment: str, name: str, params: Mapping[str, str],
                 tags: Mapping[str, str] | None = None) -> str:
    """Start (and leave open) the parent run of a sweep (tagged hri_bench.kind=sweep, plus `tags`); returns its id."""
    exp_id = ensure_experiment(uri, experiment)
    client = MlflowClient(uri)
    run = client.create_run(exp_id, run_name=name, tags={"hri_bench.kind": "sweep", **(tags or {})})
    _log_params(client, run.info.run_id, params)
    return run.info.run_id


def end_parent(uri: str, run_id: str, status: str = "FINISHED", tags: Mapping[str, str] | None = None) -> None:
    """End a sweep's parent run FINISHED, FAILED or KILLED (with tags, e.g. the stop reason)."""
    client = MlflowClient(uri)
    if tags:
        client.log_batch(run_id, tags=[RunTag(k, v) for k, v in tags.items()])
    client.set_terminated(run_id, status=status)


def mark_killed(uri: str, run_id: str, reason: str) -> None:
    """End a trial run left RUNNING by a job that is gone (killed by the scheduler, its node lost)."""
    _close(MlflowClient(uri), run_id, "KILLED", {"error": reason[:5000], STOP_TAG: "job ended"})


def _log_params(client: MlflowClient, run_id: str, params: Mapping[str, str]) -> None:
    items = [Param(k, v[:6000]) for k, v in params.items()]
    for i in range(0, len(items), 100):
        client.log_batch(run_id, params=items[i:i + 100])


class TrialLogger:
    """Batched logging into one open run (each log_metric costs ~25 ms on sqlite: batch everything). Each write
    holds SIGTERM/SIGINT until it is done (signals.held): a trial stopped mid-write could not mark its run KILLED."""

    def __init__(self, client: MlflowClient, run_id: str) -> None:
        self.client, self.run_id = client, run_id

    @signals.held()
    def params(self, params: Mapping[str, str]) -> None:
        _log_params(self.client, self.run_id, params)

    def metrics(self, values: Mapping[str, float], step: int = 0) -> None:
        self._log([(k, v, step) for k, v in values.items()])

    def series(self, key: str, values: list[float]) -> None:
        """One metric over steps 0..n-1 (e.g. the reward of each test episode), in one call."""
        self._log([(key, v, i) for i, v in enumerate(values)])

    @signals.held()
    def _log(self, entries: list[tuple[str, float, int]]) -> None:
        now = int(time.time() * 1000)
        items = [Metric(k, float(v), now, step) for k, v, step in entries]
        for i in range(0, len(items), 500):  # MLflow's log_batch takes at most 1000 metrics
            self.client.log_batch(self.run_id, metrics=items[i:i + 500])

    @signals.held()
    def tags(self, tags: Mapping[str, str]) -> None:
        self.client.log_batch(self.run_id, tags=[RunTag(k, str(v)) for k, v in tags.items()])

    @signals.held()
    def figure(self, fig: Any, name: str) -> None:
        self.client.log_figure(self.run_id, fig, name)

    @signals.held()
    def text(self, text: str, name: str) -> None:
        self.client.log_text(self.run_id, text, name)

    @signals.held()
    def artifacts(self, directory: str | os.PathLike, path: str) -> None:
        """A directory's files (e.g. a trained model) under artifact path `path`."""
        self.client.log_artifacts(self.run_id, str(directory), path)

    @signals.held()
    def npz(self, arrays: Mapping[str, Any], name: str) -> None:
        """Numpy arrays (None values skipped) as one compressed .npz artifact."""
        import tempfile

        import numpy as np

        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, name)
            np.savez_compressed(path, **{k: v for k, v in arrays.items() if v is not None})
            self.client.log_artifact(self.run_id, path)

    @signals.held()
    def dict(self, data: Mapping, name: str) -> None:
        self.client.log_dict(self.run_id, dict(data), name)


@contextmanager
def trial_run(uri: str, experiment: str, name: str, tags: Mapping[str, str],
              parent: str | None = None) -> Iterator[TrialLogger]:
    """An MLflow run for one trial, child of the sweep's parent run `parent` when there is one.

    The run ends FINISHED; KILLED (tags `hri_bench.stop_reason` = the signal, `error`) if SIGTERM/SIGINT stop
    it (hri_bench/signals.py); FAILED (the error as a tag) if the trial raises.
    """
    exp_id = ensure_experiment(uri, experiment)
    client = MlflowClient(uri)
    all_tags = dict(tags)
    if parent:
        all_tags["mlflow.parentRunId"] = parent
    earlier = signals.last  # a signal received before this trial began did not stop it
    signals.hold()  # a signal while the run is created would leave it open for good: raised just below instead
    try:
        run = client.create_run(exp_id, run_name=name, tags=all_tags)
    except BaseException:
        signals.release()
        raise
    run_id = run.info.run_id
    try:
        signals.release()
        yield TrialLogger(client, run_id)
    except BaseException as e:
        if isinstance(e, SystemExit | KeyboardInterrupt):  # asked to stop (e.g. submitit requeueing a pre-empted job)
            _close(client, run_id, "KILLED", {"error": f"{type(e).__name__}: {e}"[:5000], STOP_TAG: type(e).__name__})
            raise
        stop = signals.stopped_by(e, before=earlier)  # the signal that stopped it (a library may have replaced its error)
        if stop is not None:
            _close(client, run_id, "KILLED", {"error": str(stop), STOP_TAG: stop.name})
            if stop is e:
                raise
            raise stop from e
        _close(client, run_id, "FAILED", {"error": f"{type(e).__name__}: {e}"[:5000]})
        raise
    signals.hold()  # the trial is done: a signal now is raised once its run says FINISHED
    try:
        client.set_terminated(run_id, status="FINISHED")
    finally:
        signals.release()


def _close(client: MlflowClient, run_id: str, status: str, tags: Mapping[str, str]) -> None:
    """End a run that did not finish; a store that fails now must not hide the trial's own error."""
    try:
        client.log_batch(run_id, tags=[RunTag(k, v) for k, v in tags.items()])
        client.set_terminated(run_id, status=status)
    except Exception as e:  # noqa: BLE001
        print(f"hri_bench: error: cannot mark run {run_id} {status}: {_first_line(e)}", file=sys.stderr)


# --- Sweeps: resume, membership, failure reports (hri_bench/__main__.py, hri_bench/callbacks.py) ---------------

TRIAL_TAG = "trial."  # parent-run tag `trial.<hash>` = id of the run that holds that trial's result
EXPORTED_TAG = "exported."  # parent-run tag `exported.<hash>` = the export (and run id there) holding it


@dataclass(frozen=True)
class RunInfo:
    """What sweeps and reports need of one run."""

    run_id: str
    name: str
    status: str
    tags: dict[str, str]
    metrics: dict[str, float]
    params: dict[str, str]
    start_time: int | None = None  # ms since the epoch, as MLflow stores it
    end_time: int | None = None  # None while running (or if the run was never ended)


def _info(run: Run) -> RunInfo:
    return RunInfo(run.info.run_id, run.info.run_name or "", run.info.status, dict(run.data.tags),
                   dict(run.data.metrics), dict(run.data.params), run.info.start_time, run.info.end_time)


def _search(uri: str, experiment: str, filter_string: str, max_results: int = 1) -> list[RunInfo]:
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        return []
    runs = client.search_runs([exp.experiment_id], filter_string, max_results=max_results,
                              order_by=["attributes.start_time DESC"])
    return [_info(r) for r in runs]


def find_finished(uri: str, experiment: str, trial_hash: str) -> RunInfo | None:
    """The latest FINISHED run of the experiment tagged with this trial hash (a resumed sweep skips it)."""
    found = _search(uri, experiment, f"tags.trial_hash = '{trial_hash}' and attributes.status = 'FINISHED'")
    return found[0] if found else None


@signals.held()  # written inside a running trial: as TrialLogger's writes
def note_trial(uri: str, parent: str | None, trial_hash: str, run_id: str) -> None:
    """Record on the sweep's parent run (if any) which run holds this trial: run here, or skipped as finished."""
    if parent:
        MlflowClient(uri).set_tag(parent, TRIAL_TAG + trial_hash, run_id)


@signals.held()
def note_exported(uri: str, parent: str | None, trial_hash: str, where: str) -> None:
    """Record on the sweep's parent run (if any) that this trial was skipped as finished in a committed export."""
    if parent:
        MlflowClient(uri).set_tag(parent, EXPORTED_TAG + trial_hash, where[:5000])


def sweep_exported(parent: RunInfo) -> dict[str, str]:
    """trial hash -> where in the export, of every trial the sweep skipped as exported (not in this store)."""
    return {k[len(EXPORTED_TAG):]: v for k, v in parent.tags.items() if k.startswith(EXPORTED_TAG)}


def get_run(uri: str, run_id: str) -> RunInfo:
    """One run's status, tags, metrics and params."""
    return _info(MlflowClient(uri).get_run(run_id))


def children(uri: str, parent_id: str) -> list[RunInfo]:
    """Runs started under this parent run (the trials a sweep ran, not the ones it skipped)."""
    client = MlflowClient(uri)
    exp_id = client.get_run(parent_id).info.experiment_id
    runs, token = [], None
    while True:
        page = client.search_runs([exp_id], f"tags.`mlflow.parentRunId` = '{parent_id}'", max_results=1000,
                                  page_token=token)
        runs += [_info(r) for r in page]
        token = page.token
        if not token:
            return runs


def sweep_members(parent: RunInfo) -> dict[str, str]:
    """trial hash -> run id of every trial of a sweep (its parent run's `trial.<hash>` tags)."""
    return {k[len(TRIAL_TAG):]: v for k, v in parent.tags.items() if k.startswith(TRIAL_TAG)}


def latest_sweep(uri: str, experiment: str, sweep: str, scale: str | None) -> RunInfo | None:
    """The most recently started parent run of the named sweep at this scale."""
    where = f"tags.`hri_bench.kind` = 'sweep' and tags.sweep = '{sweep}'"
    if scale is not None:
        where += f" and tags.scale = '{scale}'"
    found = _search(uri, experiment, where)
    return found[0] if found else None


def sweep_parents(uri: str, experiment: str) -> list[RunInfo]:
    """Every sweep parent run of the experiment (tagged hri_bench.kind=sweep), latest first."""
    return _search(uri, experiment, "tags.`hri_bench.kind` = 'sweep'", max_results=50_000)


def runs_frame(uri: str, run_ids: list[str]) -> pd.DataFrame:
    """mlflow.search_runs' DataFrame (columns run_id, status, start_time, params.*, metrics.*, tags.*) of these runs."""
    import pandas as pd

    client = MlflowClient(uri)
    frames = []
    by_exp: dict[str, list[str]] = {}
    for run_id in run_ids:
        by_exp.setdefault(client.get_run(run_id).info.experiment_id, []).append(run_id)
    mlflow.set_tracking_uri(uri)
    for exp_id, ids in by_exp.items():
        for i in range(0, len(ids), 100):
            quoted = ", ".join(f"'{r}'" for r in ids[i:i + 100])
            frames.append(mlflow.search_runs([exp_id], f"attributes.run_id IN ({quoted})", output_format="pandas"))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def download_artifact(uri: str, run_id: str, path: str, dst: str | os.PathLike) -> Path:
    """Copy one artifact of a run into directory `dst`; returns the local path."""
    return Path(MlflowClient(uri).download_artifacts(run_id, path, str(dst)))


def log_files(uri: str, run_id: str, files: list[Path], artifact_path: str) -> None:
    """Attach files (e.g. figures) to an existing run, finished or not, under `artifact_path`."""
    client = MlflowClient(uri)
    for f in files:
        client.log_artifact(run_id, str(f), artifact_path)


def log_text_to(uri: str, run_id: str, text: str, name: str) -> None:
    """A text artifact (e.g. a sweep's composed config) on an existing run."""
    MlflowClient(uri).log_text(run_id, text, name)
