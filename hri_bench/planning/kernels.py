"""The planner's hot kernels, compiled ahead of time and shared through a disk cache.

A kernel is a pure function of tensors whose derivatives come from autograd (values, gradients, Hessians,
vector-Jacobian products). With compilation on (``planner.compile``), its first call traces it to a flat
graph of aten ops (``make_fx`` with a symbolic batch size, so autograd's backward passes become plain ops),
exports that graph with a dynamic batch dimension and compiles it with AOTInductor into one shared library.
The library is cached under ``<cache_dir>/kernels/`` by a key naming everything baked into it (the kernel,
the constants of the reward it differentiates, the shapes but the batch size, the source of the modules it
runs, torch and the CPU's vector ISA), so every later call, process, joblib worker and trial of a sweep loads
it in milliseconds instead of compiling again. One library serves every batch size: batch compaction (the
optimisers drop converged rows every iteration) never recompiles.

With compilation off each kernel runs its eager implementation. Both compute the same mathematics (the
compiled graph may order floating-point operations differently: values agree to ~1e-13 per call).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from hri_bench.planning import kernel_files

log = logging.getLogger(__name__)

PACKAGE = Path(__file__).resolve().parent.parent
# The modules whose code a kernel runs (features, rewards, dynamics, the humans' reward terms, the derivative
# kernels and autograd Hessians, the black-box network and its planner-facing model): a change in any of them
# changes the key of every kernel. A directory counts with every .py file under it. The optimisers that only
# call kernels (Newton's loop, L-BFGS, the nested planner, the human models) are not sources, so editing them
# recompiles nothing; tests/test_compiled_kernels.py checks that every module a reward kernel's trace runs is
# here (the network's two kernels are not checked there; their traced functions are in model.py).
SOURCES = ("world", "humans", "planning/kernels.py", "planning/derivatives.py", "planning/hessians.py",
           "learners/blackbox/encoding.py", "learners/blackbox/network.py", "learners/blackbox/model.py")
EXAMPLE_ROWS = 7  # batch size of the tracing examples: not 0 or 1, which the tracer would specialise on


@dataclass
class Settings:
    """Process-wide switch of the compiled path and where compiled kernels are cached."""

    enabled: bool = False
    root: Path | None = None  # None: a temporary directory of this process


_SETTINGS = Settings()


def configure(enabled: bool, root: str | os.PathLike | None = None) -> None:
    """Switch compilation on/off for this process and set the kernel cache (`<cache_dir>/kernels`)."""
    _SETTINGS.enabled = bool(enabled)
    _SETTINGS.root = None if root is None else Path(root).resolve()


def enabled() -> bool:
    return _SETTINGS.enabled


@contextlib.contextmanager
def compiled(on: bool = True, root: str | os.PathLike | None = None) -> Iterator[None]:
    """Temporarily switch the compiled path (tests, benchmarks)."""
    previous = Settings(_SETTINGS.enabled, _SETTINGS.root)
    configure(on, root if root is not None else previous.root)
    try:
        yield
    finally:
        _SETTINGS.enabled, _SETTINGS.root = previous.enabled, previous.root


_SOURCE_HASH: str | None = None


def source_hash() -> str:
    """Hash of the source files of SOURCES (computed once per process)."""
    global _SOURCE_HASH
    if _SOURCE_HASH is None:
        h = hashlib.sha256()
        for src in SOURCES:
            root = PACKAGE / src
            for path in sorted(root.rglob("*.py")) if root.is_dir() else [root]:
                h.update(str(path.relative_to(PACKAGE)).encode())
                h.update(path.read_bytes())
        _SOURCE_HASH = h.hexdigest()[:16]
    return _SOURCE_HASH


def machine() -> str:
    """The CPU the compiled code is specialised for (architecture and vector ISA), part of every key."""
    return kernel_files.machine(_root())


def _root() -> Path:
    if _SETTINGS.root is None:
        _SETTINGS.root = Path(tempfile.mkdtemp(prefix="hri_bench_kernels_"))
    _SETTINGS.root.mkdir(parents=True, exist_ok=True)
    return _SETTINGS.root


_LOADED: dict[Path, Callable[..., Any]] = {}  # library path -> its entry point, shared by every Kernel of the process


class Kernel:
    """A function of tensors with an eager implementation and a compiled one (see the module doc).

    `fn` is what gets traced: plain torch code, autograd allowed, no data-dependent Python branches.
    `eager` (default: `fn`) is what runs with compilation off; it must compute the same values.
    `signature` names every constant `fn` bakes in (reward weights that are not inputs, shapes of
    features, ...): two kernels with equal name and signature must compute the same function.
    `static` lists the argument positions without a batch dimension (e.g. weight vectors); every other
    argument's dimension 0 is the batch, of one size across arguments.
    """

    def __init__(self, name: str, fn: Callable[..., Any], signature: str, static: Sequence[int] = (),
                 eager: Callable[..., Any] | None = None) -> None:
        self.name, self.fn, self.signature = name, fn, signature
        self.static = frozenset(static)
        self.eager = eager or fn
        self._runners: dict[tuple, Callable[..., Any]] = {}

    def __call__(self, *args: torch.Tensor) -> Any:
        if not _SETTINGS.enabled:
            return self.eager(*args)
        shapes = tuple(tuple(a.shape) if i in self.static else tuple(a.shape[1:]) for i, a in enumerate(args))
        run = self._runners.get(shapes)
        if run is None:
            run = self._runners[shapes] = self._load(args, shapes)
        out = run([a.contiguous() for a in args])  # the library's flat outputs
        return out[0] if len(out) == 1 else tuple(out)

    # ------------------------------------------------------------------ compile and cache
    def key(self, args: Sequence[torch.Tensor], shapes: tuple) -> str:
        dtypes = tuple(str(a.dtype) for a in args)
        text = repr((self.name, self.signature, shapes, dtypes, sorted(self.static), source_hash(), torch.__version__,
                     machine()))
        return f"{self.name}-{hashlib.sha256(text.encode()).hexdigest()[:20]}"

    def _load(self, args: Sequence[torch.Tensor], shapes: tuple) -> Callable[..., Any]:
        key = self.key(args, shapes)
        root = _root()
        path = root / f"{key}.pt2"
        if path in _LOADED:
            return _LOADED[path]
        with kernel_files.locked(root / f"{key}.lock"):  # one process compiles, the others wait and load
            runner = kernel_files.load(path)
            if runner is None:
                t0 = time.process_time()
                self._compile(args, path)
                log.info("compiled kernel %s in %.1f CPU-s", key, time.process_time() - t0)
                runner = kernel_files.load(path)
                if runner is None:
                    raise RuntimeError(f"compiled kernel {path} cannot be loaded")
        _LOADED[path] = runner
        return runner

    def _examples(self, args: Sequence[torch.Tensor]) -> list[torch.Tensor]:
        """Tracing examples: every batched argument resized to EXAMPLE_ROWS rows (repeating its rows)."""
        out = []
        for i, a in enumerate(args):
            a = a.detach()
            if i not in self.static:
                reps = -(-EXAMPLE_ROWS // max(a.shape[0], 1))
                a = a.repeat(reps, *([1] * (a.dim() - 1)))[:EXAMPLE_ROWS] if a.shape[0] else a.new_zeros(
                    EXAMPLE_ROWS, *a.shape[1:])
            out.append(a.contiguous())
        return out

    def _compile(self, args: Sequence[torch.Tensor], path: Path) -> None:
        from torch._inductor import aoti_compile_and_package
        from torch.export import Dim, export
        from torch.fx.experimental.proxy_tensor import make_fx

        examples = self._examples(args)
        fn = self.fn

        def flat(*xs: torch.Tensor) -> Any:  # a plain function of the tensors (make_fx reads the signature)
            return fn(*xs)

        with _quiet_torch():
            graph = make_fx(flat, tracing_mode="symbolic", _allow_non_fake_inputs=True)(*examples)
            batch = Dim("batch", min=1, max=1 << 24)
            dynamic = tuple(None if i in self.static else {0: batch} for i in range(len(examples)))
            program = export(graph, tuple(examples), dynamic_shapes=dynamic, strict=False)
        tmp = path.with_name(f".{os.getpid()}-{path.name}")  # same directory: the rename is atomic
        try:
            with _quiet_torch():
                aoti_compile_and_package(program, package_path=str(tmp))
            os.replace(tmp, path)  # atomic: a reader never sees half a library
        finally:
            tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def _quiet_torch() -> Iterator[None]:
    """Silence the FutureWarnings torch 2.13's export/AOTInductor raise about their own pytree use (LeafSpec)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r".*LeafSpec.*", category=FutureWarning)
        yield


def signature_of(obj: Any, exclude: Sequence[str] = ()) -> str:
    """A stable text of an object's configuration (its attributes but `exclude`; tensors by value) for kernel keys."""
    def text(v: Any) -> str:
        if isinstance(v, torch.Tensor):
            return f"tensor({v.dtype}, {tuple(v.shape)}, {v.detach().cpu().flatten().tolist()})"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k!r}: {text(x)}" for k, x in sorted(v.items())) + "}"
        if isinstance(v, list | tuple):
            return "[" + ", ".join(text(x) for x in v) + "]"
        if callable(v) and hasattr(v, "__qualname__"):
            return f"{getattr(v, '__module__', '')}.{v.__qualname__}"
        return repr(v)

    cls = type(obj)
    return f"{cls.__module__}.{cls.__qualname__}" + text({k: v for k, v in vars(obj).items()
                                                        if k not in exclude and not k.startswith("_")})
