"""SIGTERM and SIGINT as an exception, so that a stopped trial or sweep still closes its MLflow run.

Cluster schedulers stop jobs with SIGTERM (scancel, time limits, pre-emption), and Python's default for it
ends the process at once: the trial's run would stay RUNNING for good. Inside `stop_on_signals()` either
signal raises `Stopped`, which `tracking.trial_run` turns into a KILLED run tagged with the signal; further
signals are ignored while that clean-up runs.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

SIGNALS = (signal.SIGTERM, signal.SIGINT)
last: Stopped | None = None  # the last signal this process was stopped by (read by the sweep's parent run)
_holding = False  # inside hold()/release(): a signal waits
_pending = False  # a signal arrived while holding


class Stopped(BaseException):
    """The process received SIGTERM or SIGINT (a BaseException, like KeyboardInterrupt: no `except Exception`
    on the way swallows it)."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"stopped by {self.name}")

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """The shell's convention for a process ended by this signal."""
        return 128 + self.signum


def _raise(signum: int, frame: object) -> None:
    global last, _pending
    for s in SIGNALS:  # once: the handlers that close runs must not be interrupted in turn
        signal.signal(s, signal.SIG_IGN)
    last = Stopped(signum)
    if _holding:
        _pending = True  # raised by `release`
        return
    raise last


def stopped_by(e: BaseException, before: Stopped | None = None) -> Stopped | None:
    """The `Stopped` behind `e`: `e` itself, one in its chain, or else the signal this process received
    (if it is not `before`, the one already received when the caller started).

    The signal's exception is raised wherever the main thread is, library code included; a library whose
    clean-up then fails (OmegaConf's flag context, seen in tests) raises a new error in its place, chained to
    the `Stopped` or not. A signal received is still the reason the trial ended.
    """
    seen: set[int] = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, Stopped):
            return e
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return last if last is not before else None


def hold() -> None:
    """Hold SIGTERM/SIGINT back until `release`, which raises the `Stopped` of one that arrived meanwhile.

    For steps a stopped trial could not undo: a signal while MLflow creates a trial's run would leave the run
    open on the server with no one holding its id to close it (seen once on Slurm: a run closed as "job ended"
    by the launcher instead of KILLED by its own trial). Call `release` inside the `try` that handles `Stopped`.
    Held in Python, not by the OS's signal mask: a process-directed signal goes to any thread that does not
    block it, and torch, MLflow and tqdm start threads of their own.
    """
    global _holding
    _holding = True


def release() -> None:
    """Undo `hold` (idempotent); raises the `Stopped` of a signal that arrived while holding."""
    global _holding, _pending
    _holding = False
    if _pending:
        _pending = False
        raise last


@contextmanager
def held() -> Iterator[None]:
    """`hold` over the block, then `release` (raising a signal that arrived meanwhile). Inside an outer hold the
    block changes nothing: the outer release raises it. Also a decorator (`@held()`), for a function that writes.

    For writes to the tracking store: a signal raised inside MLflow's SQLAlchemy session can leave the sqlite
    database locked or the client's connection pool stuck, so the KILLED status could not be written after it
    (seen in tests/test_errors.py under load: "cannot mark run ... KILLED: database is locked")."""
    if _holding:
        yield
        return
    hold()
    try:
        yield
    finally:
        release()


def install() -> dict[int, object] | None:
    """Make SIGTERM/SIGINT raise `Stopped` from now on; returns the previous handlers (None off the main thread,
    where Python cannot set handlers: the process's main thread then keeps its own)."""
    global last, _holding, _pending
    if threading.current_thread() is not threading.main_thread():
        return None
    last, _holding, _pending = None, False, False  # a signal counts from here (`stopped_by`)
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s in SIGNALS:
        signal.signal(s, _raise)
    return previous


def restore(previous: dict[int, object] | None) -> None:
    """Put back the handlers `install` replaced."""
    for s, handler in (previous or {}).items():
        if handler is not None:  # None: a handler set outside Python, which cannot be put back
            signal.signal(s, handler)  # type: ignore[arg-type]


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGTERM/SIGINT raise `Stopped` inside the block; the previous handlers are back after it."""
    previous = install()
    try:
        yield
    finally:
        restore(previous)


class TrialStopped(RuntimeError):
    """A sweep's trial ended by a signal (its run is KILLED), raised as an ordinary exception so that the
    launcher records it as that trial's outcome and the other trials go on."""
