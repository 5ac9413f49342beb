"""The compiled kernels (planning/kernels.py) equal the eager ones; the kernel cache compiles once and heals.

The compiled-path tests share one kernel cache per test session (tests/conftest.py `kernel_cache`), so each
kernel compiles once even across xdist workers; they are split over three files (this one, the Hessian and
the planner's) so that two workers compile at once. Every test here is marked `compiled` and runs in
`make test-compiled` (CI runs it beside `make test`): even the cache tests' small kernels cost ~30 CPU-s each
to compile, a minute that `make test`'s 10-minute budget does not have. The check that a kernel's key covers
all the code it runs is eager and runs in `make test`.
"""

from __future__ import annotations

import logging
import platform
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from helpers import ROOT, composed

from hri_bench.planning import kernel_files, kernels
from hri_bench.planning.derivatives import RewardKernels
from hri_bench.registry import build_human
from hri_bench.world.dynamics import DTYPE

T = 5


@pytest.mark.compiled
def test_compiled_human_kernels_equal_the_eager_ones(scenario, human, kernel_cache, kernel_inputs, B=3):
    """value, vgh (rows replicated), grads, mixed_vjp and the rollout of the human's reward: compiled = eager to 1e-10."""
    k = RewardKernels(human.reward, T)
    sit, u_R, u_H = kernel_inputs(B, seed=B)
    u = u_H.reshape(B, 2 * T)
    others, trucks, theta = k._others(sit.x_R, u_R), sit.truck_positions(T, scenario.dynamics.dt), human.reward.theta
    z = torch.randn(B, 2 * T, generator=torch.Generator().manual_seed(1), dtype=DTYPE)
    calls = {
        "others": lambda: k.others(sit.x_R, u_R),
        "value": lambda: k.value(u, sit.x_H, others, trucks, theta),
        "vgh": lambda: k.vgh(u, sit.x_H, others, trucks, theta),
        "grads": lambda: k.grads(u, sit.x_H, sit.x_R, u_R, trucks, theta),
        "mixed_vjp": lambda: k.mixed_vjp(u, sit.x_H, sit.x_R, u_R, trucks, theta, z),
    }
    for name, call in calls.items():
        eager = call()
        with kernels.compiled(True, kernel_cache):
            fast = call()
        for e, f in zip(eager if isinstance(eager, tuple) else (eager,), fast if isinstance(fast, tuple) else (fast,),
                        strict=True):
            torch.testing.assert_close(f, e, rtol=1e-10, atol=1e-10, msg=name)


@pytest.mark.compiled
def test_a_kernel_is_compiled_once_then_loaded_from_the_cache(human, kernel_cache, kernel_inputs, caplog):
    """A second, fresh RewardKernels of the same reward finds the library on disk: nothing is compiled."""
    sit, u_R, _ = kernel_inputs(4, seed=0)
    with kernels.compiled(True, kernel_cache):
        RewardKernels(human.reward, T).others(sit.x_R, u_R)  # compiled here or by the test above
        kernels._LOADED.clear()  # as in a new process
        caplog.clear()
        with caplog.at_level(logging.INFO, logger="hri_bench.planning.kernels"):
            RewardKernels(human.reward, T).others(sit.x_R, u_R)
    assert not [r for r in caplog.records if "compiled kernel" in r.getMessage()]


@pytest.mark.compiled
def test_a_corrupt_cached_kernel_is_moved_aside_and_rebuilt(tmp_path, caplog):
    """A truncated library is not loaded: it is moved aside with a warning naming it and compiled again.
    (A two-op kernel: what is tested is the cache, and the reward's kernels take a minute each to compile.)"""
    x = torch.randn(4, 3, dtype=DTYPE, generator=torch.Generator().manual_seed(0))

    def square_sum(x: torch.Tensor) -> torch.Tensor:
        return (x * x).sum(-1)

    with kernels.compiled(True, tmp_path):
        expected = kernels.Kernel("square_sum", square_sum, "test")(x)
        (lib,) = tmp_path.glob("square_sum-*.pt2")
        lib.write_bytes(lib.read_bytes()[:1000])
        kernels._LOADED.clear()
        with caplog.at_level(logging.WARNING, logger="hri_bench.planning.kernel_files"):
            again = kernels.Kernel("square_sum", square_sum, "test")(x)
    torch.testing.assert_close(again, expected, rtol=0, atol=0)
    assert any(lib.name in r.getMessage() and "moved to" in r.getMessage() for r in caplog.records)
    assert list(tmp_path.glob("square_sum-*.pt2.corrupt-*"))


def test_the_cpu_part_of_a_key_is_remembered_so_a_warm_process_does_not_import_inductor(tmp_path, monkeypatch):
    """The first process asks inductor for the vector ISA and writes it to the kernel cache; a later one (here a
    fresh interpreter) reads it there and never imports torch._inductor; a damaged memo is asked again."""
    monkeypatch.setattr(kernel_files, "_ISA", {})
    isa = kernel_files.machine(tmp_path)
    (memo,) = tmp_path.glob("isa-*.txt")
    from torch._inductor import cpu_vec_isa

    assert isa == f"{platform.machine()}-{cpu_vec_isa.pick_vec_isa()}" == memo.read_text().strip()
    probe = ("import sys; from pathlib import Path; from hri_bench.planning import kernel_files; "
             f"print(kernel_files.machine(Path({str(tmp_path)!r})), 'torch._inductor' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, check=True).stdout
    assert out.strip().rsplit(" ", 1) == [isa, "False"]  # the ISA may be several words
    memo.write_text("\x00 half a line")
    monkeypatch.setattr(kernel_files, "_ISA", {})
    assert kernel_files.machine(tmp_path) == isa == memo.read_text().strip()


def test_an_isa_of_several_words_is_remembered_too(tmp_path, monkeypatch):
    """Inductor names a CPU with VNNI "avx512 avx512_vnni": a memo of words separated by spaces is read back as it
    is, not taken for a damaged one and asked again (which would import torch._inductor in every process)."""
    monkeypatch.setattr(kernel_files, "_ISA", {})
    memo = tmp_path / f"isa-{kernel_files._fingerprint()}.txt"
    memo.write_text(f"{platform.machine()}-avx512 avx512_vnni\n")
    assert kernel_files.machine(tmp_path) == f"{platform.machine()}-avx512 avx512_vnni"
    from torch._inductor import cpu_vec_isa

    isa = f"{platform.machine()}-{cpu_vec_isa.pick_vec_isa()}"
    for damaged in ("avx512 avx512_vnni", f"{platform.machine()}-avx512  avx512_vnni", f"{platform.machine()}-avx512 \x00"):
        memo.write_text(damaged + "\n")
        monkeypatch.setattr(kernel_files, "_ISA", {})
        assert kernel_files.machine(tmp_path) == isa == memo.read_text().strip()  # asked again, and rewritten


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "conf" / "human").glob("*.yaml")))
def test_every_module_a_kernel_runs_is_one_of_the_kernel_sources(scenario, kernel_inputs, name, B=2):
    """A kernel's cache key hashes only kernels.SOURCES: the code its traced function runs must all be there,
    or editing it would leave stale compiled kernels (the human's and the robot's reward kernels, eager)."""
    human = build_human(scenario, composed(f"human={name}")["human"], 1e-8, 50)
    sit, u_R, u_H = kernel_inputs(B, seed=0)
    ran: set[Path] = set()

    def record(frame, event, arg):
        if event == "call":
            ran.add(Path(frame.f_code.co_filename).resolve())

    for reward in (human.reward, scenario.robot_reward):
        k = RewardKernels(reward, T)
        u, theta = u_H.reshape(B, 2 * T), reward.theta
        others, trucks = k._others(sit.x_R, u_R), sit.truck_positions(T, scenario.dynamics.dt)
        z = torch.ones(B, 2 * T, dtype=DTYPE)
        sys.setprofile(record)
        try:
            k.others.fn(sit.x_R, u_R)
            k.value.fn(u, sit.x_H, others, trucks, theta)
            k._vgh_replicated.fn(u, sit.x_H, others, trucks, theta)
            k._vgh_by_rows.fn(u, sit.x_H, others, trucks, theta)
            k.grads.fn(u, sit.x_H, sit.x_R, u_R, trucks, theta)
            k.mixed_vjp.fn(u, sit.x_H, sit.x_R, u_R, trucks, theta, z)
        finally:
            sys.setprofile(None)
    sources = [kernels.PACKAGE / s for s in kernels.SOURCES]
    ours = {p for p in ran if p.is_relative_to(kernels.PACKAGE)}
    assert ours and all(any(p == s or p.is_relative_to(s) for s in sources) for p in ours), \
        sorted(str(p.relative_to(kernels.PACKAGE)) for p in ours)
