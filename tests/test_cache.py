"""The artifact cache heals itself: entries are verified when used, a corrupt one is moved aside and rebuilt
(to the same result as a clean build), and concurrent builders of one entry build it once."""

from __future__ import annotations

import json
import multiprocessing as mp
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import CHEAP_PLANNER, NO_PLOTS, composed, short_test, small_data

from hri_bench.cache import DONE, ArtifactCache, CacheError
from hri_bench.integrity import check_manifest, file_lock
from hri_bench.trial import run_trial

SPEC = {"what": "numbers", "n": 3}


def write_numbers(out: Path) -> None:
    (out / "numbers.json").write_text(json.dumps([1, 2, 3]))


def read_numbers(path: Path) -> list[int]:
    return json.loads((path / "numbers.json").read_text())


# --- the cache itself ---------------------------------------------------------------------------------------

def test_an_entry_is_built_once_with_a_checksum_manifest_and_then_loaded(tmp_path):
    cache, builds = ArtifactCache(tmp_path), []

    def build(out: Path) -> None:
        builds.append(out)
        write_numbers(out)

    assert cache.get_or_build("demo", SPEC, build, load=read_numbers) == [1, 2, 3]
    assert cache.get_or_build("demo", SPEC, build, load=read_numbers) == [1, 2, 3]
    path = cache.entry("demo", SPEC)
    assert len(builds) == 1 and path is not None and check_manifest(path, DONE) is None
    assert set(json.loads((path / DONE).read_text())["files"]) == {"numbers.json", "spec.json"}


@pytest.mark.parametrize("damage, problem", [
    (lambda p: (p / "numbers.json").write_text("[1, 2"), "numbers.json: 5 bytes, 9 expected"),  # truncated
    (lambda p: (p / "numbers.json").write_text("[1, 2, 4]"), "numbers.json: checksum mismatch"),  # overwritten
    (lambda p: (p / "numbers.json").unlink(), "numbers.json: missing"),
    (lambda p: (p / DONE).write_text(""), "no valid checksum manifest"),  # an entry of an older hri_bench
])
def test_a_damaged_entry_is_moved_aside_with_one_warning_and_rebuilt(tmp_path, capsys, damage, problem):
    cache = ArtifactCache(tmp_path)
    path = cache.get_or_build("demo", SPEC, write_numbers)
    damage(path)
    assert cache.entry("demo", SPEC) is None  # not verified: not served
    assert cache.get_or_build("demo", SPEC, write_numbers, load=read_numbers) == [1, 2, 3]
    [line] = capsys.readouterr().err.splitlines()
    assert line.startswith(f"hri_bench: warning: cache entry {path} is corrupt ({problem}")
    assert line.endswith("rebuilding")
    [moved] = (tmp_path / ".corrupt" / "demo").iterdir()
    assert moved.name.startswith(path.name) and str(moved) in line


def test_an_entry_its_loader_cannot_read_is_rebuilt_once(tmp_path, capsys):
    cache, calls = ArtifactCache(tmp_path), []

    def load(path: Path) -> list[int]:
        calls.append(path)
        if len(calls) == 1:
            raise ValueError("format of another version")
        return read_numbers(path)

    cache.get_or_build("demo", SPEC, write_numbers)
    assert cache.get_or_build("demo", SPEC, write_numbers, load=load) == [1, 2, 3]
    assert "cannot be read: ValueError: format of another version" in capsys.readouterr().err


def _build_slowly(root: str, log: str) -> list[int]:
    """A worker process: build the shared entry (slowly, noting each build in `log`) or load it."""
    def build(out: Path) -> None:
        with open(log, "a") as f:
            f.write("built\n")
        time.sleep(0.5)
        write_numbers(out)

    return ArtifactCache(root).get_or_build("demo", SPEC, build, load=read_numbers)


def test_concurrent_builders_of_one_entry_build_it_once(tmp_path):
    log = tmp_path / "builds.log"
    with mp.get_context("spawn").Pool(4) as pool:
        results = pool.starmap(_build_slowly, [(str(tmp_path / "cache"), str(log))] * 4)
    assert results == [[1, 2, 3]] * 4
    assert log.read_text() == "built\n"


def test_offer_never_waits_for_another_builder(tmp_path):
    cache = ArtifactCache(tmp_path)
    with file_lock(tmp_path / ".locks" / "demo" / f"{cache.path('demo', SPEC).name}.lock"):
        assert cache.offer("demo", SPEC, write_numbers) is False  # held by "another process": skipped
    assert cache.offer("demo", SPEC, write_numbers) is True
    assert cache.offer("demo", SPEC, write_numbers) is False  # there already


def test_an_unwritable_cache_is_an_error_naming_it(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(CacheError, match=f"cache_dir {tmp_path / 'file'}"):
        ArtifactCache(tmp_path / "file").get_or_build("demo", SPEC, write_numbers)


def test_without_a_cache_dir_every_call_builds(tmp_path):
    cache = ArtifactCache(None)
    assert cache.entry("demo", SPEC) is None
    assert cache.get_or_build("demo", SPEC, write_numbers, load=read_numbers) == [1, 2, 3]


# --- each kind of entry a trial uses, corrupted: the rebuild gives the clean build's result ----------------

FAST = [*short_test(1, 1), *CHEAP_PLANNER, *NO_PLOTS, *small_data()]  # one test step: the reward is compared
TOM = ["learner=tom", "n_samples=10"]
MB = ["learner=mb_off", "n_samples=10", "learner.training.pretrain_epochs=2", "learner.training.epochs=2"]
PPO = ["learner=ppo", "learner.n_envs=4", "learner.rollout_steps=32", "+learner.ppo.batch_size=32",
       "+learner.ppo.n_epochs=1"]


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def contents(path: Path) -> object:
    """What a cached file holds, comparable with == (arrays and tensors as nested lists)."""
    if path.suffix == ".npz":
        with np.load(path) as z:
            return {k: z[k].tolist() for k in z.files}
    if path.suffix == ".json":
        return json.loads(path.read_text())
    if path.suffix == ".zip":  # an SB3 model: the policy's parameters
        from stable_baselines3 import PPO as SB3PPO

        return {k: v.tolist() for k, v in SB3PPO.load(path, device="cpu").policy.state_dict().items()}
    saved = torch.load(path, weights_only=True)  # a black-box network
    return {k: ({n: t.tolist() for n, t in v.items()} if isinstance(v, dict) else
                v.tolist() if isinstance(v, torch.Tensor) else v) for k, v in saved.items()}


@pytest.mark.e2e
@pytest.mark.parametrize("overrides, kind, file", [
    (TOM, "data", "data.npz"),                                  # tom's (and mb_off's) off-policy dataset (*)
    (TOM, "model", "weights.json"),                             # tom's IRL weights
    (MB, "model", "model.pt"),                                  # mb_off's network
    (MB, "pretrained", "model.pt"),                             # the shared pre-trained network (*)
    ([*PPO, "n_samples=32", "learner.checkpoints=[]"], "model", "model.zip"),  # a PPO checkpoint (below)
])
def test_a_corrupt_entry_is_rebuilt_to_the_clean_builds_result(tmp_path, capsys, overrides, kind, file):
    cfg = composed(*FAST, *overrides, f"cache_dir={tmp_path}")
    if file == "model.zip":  # the 32-step model is the checkpoint a 64-step run cached on its way
        run_trial(composed(*FAST, *PPO, "n_samples=64", "learner.checkpoints=[32]", f"cache_dir={tmp_path}"))
    clean = run_trial(cfg)
    assert file != "model.zip" or clean.summary["model_from_cache"] == 1.0
    [entry] = [e for e in (tmp_path / kind).iterdir() if (e / file).exists() and
               (kind != "data" or json.loads((e / "spec.json").read_text())["name"] == "off_policy") and
               (file != "model.zip" or e == clean.model_dir)]
    kept = tmp_path / "clean" / file
    kept.parent.mkdir()
    kept.write_bytes((entry / file).read_bytes())
    _truncate(entry / file)
    if kind != "model":  # (*) read only to train: without the cached model the trial trains again
        shutil.rmtree(tmp_path / "model")
    capsys.readouterr()
    again = run_trial(cfg)
    warnings = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("hri_bench: warning:")]
    assert len(warnings) == 1 and f"cache entry {entry} is corrupt ({file}: " in warnings[0]
    assert check_manifest(entry, DONE) is None  # rebuilt in place and verified
    assert contents(entry / file) == contents(kept)
    assert again.summary["test_reward"] == clean.summary["test_reward"]
    assert (again.measures["reward"] == clean.measures["reward"]).all()
