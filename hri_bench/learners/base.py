"""Common base of learners: built from config, `fit` returns the robot that runs the test episodes.

A learner that trains (tom, mb_*, ppo) subclasses `TrainedLearner`: it names the spec that determines
its trained artifact, `train(out)` collects data within the budget, trains and saves into the directory
`out`, and `load(dir)` turns a saved artifact into a robot. `fit` looks the artifact up in the cache
first, so a repeated trial neither recollects nor retrains, and a transfer trial can load a model trained
against another human. What `train` writes beside the model is logged with the trial: `learned.json`
(scalars such as IRL weights) and `curves.json` ({name: [values]}: training curves).
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hri_bench.cache import ArtifactCache
from hri_bench.data.collect import Collector
from hri_bench.data.dataset import SCHEMA_VERSION, Dataset
from hri_bench.humans.base import HumanSimulator
from hri_bench.planning.nested import NestedPlanner
from hri_bench.robots import Robot
from hri_bench.settings import TrialSettings
from hri_bench.world.scenario import Scenario

MODEL_SCHEMA = 1  # bump when a learner's saved format changes: old cache entries are then not found


@dataclass
class TrialSetup:
    """What a learner may use: the trial's checked settings and the objects built from them (the task, the
    planner, the ground-truth human, the cache).

    `human` is the ground truth the robot is tested against; `train_human` (config key of the same name;
    default: the same human) is the one whose data the learner trains on, so a transfer trial tests a model
    trained against another human without retraining. `collector` gathers data from `train_human`.
    """

    settings: TrialSettings
    scenario: Scenario
    planner: NestedPlanner
    human: HumanSimulator
    cache: ArtifactCache = field(default_factory=lambda: ArtifactCache(None))
    train_human: HumanSimulator | None = None
    learner: Learner | None = None  # built (and its config checked) by trial.build_setup

    @property
    def n_samples(self) -> int:
        return self.settings.n_samples

    @property
    def seed(self) -> int:
        return self.settings.seed

    @property
    def progress(self) -> bool:
        return self.settings.progress

    @property
    def data_human(self) -> HumanSimulator:
        """The human the learner's data comes from (the tested human unless `train_human` is set)."""
        return self.train_human if self.train_human is not None else self.human

    @property
    def collector(self) -> Collector:
        return Collector(self.scenario, self.data_human, self.planner, self.settings.data.config, self.seed,
                         self.progress)

    def dataset(self, name: str, n: int, build: Callable[[], Dataset], **depends: Any) -> Dataset:
        """A dataset from the cache, or `build()` saved there: keyed by world, human, data config, name, n, seed.

        Pass what else determines the data in `depends` (e.g. planner=settings.planner_config for planning
        collectors). Not the learner: isolation data is shared by every learner that pre-trains on it.
        """
        s = self.settings
        spec = {"schema": SCHEMA_VERSION, "scenario": s.scenario, "human": s.data_human.config, "data": s.data.config,
                "name": name, "n": int(n), "seed": self.seed, **depends}
        return self.cache.get_or_build("data", spec, lambda out: build().save(out / "data.npz"),
                                       load=lambda path: Dataset.load(path / "data.npz"))

    def base_spec(self) -> dict[str, Any]:
        """The config that determines any trained artifact of this trial (not tracking or test settings)."""
        s = self.settings
        return {"schema": MODEL_SCHEMA, "scenario": s.scenario, "human": s.data_human.config,
                "planner": s.planner_config, "data": s.data.config, "learner": s.learner, "n_samples": self.n_samples,
                "seed": self.seed}


class Learner(ABC):
    """Turns up to `n_samples` executed interaction steps with the human into a robot policy."""

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        self.cfg, self.setup = cfg, setup

    @abstractmethod
    def fit(self) -> Robot:
        """Collect data within the budget, train, and return the robot to evaluate."""

    def logged_params(self) -> dict[str, float]:
        """Learned quantities worth logging (e.g. IRL weights); none by default."""
        return {}

    def curves(self) -> dict[str, list[float]]:
        """Training curves worth logging (metric name -> values by step); none by default."""
        return {}

    def artifact_dir(self) -> Path | None:
        """Directory of the trained model, logged as the run's `model/` artifact; None if nothing is trained."""
        return None


class TrainedLearner(Learner):
    """A learner whose trained artifact is cached under the hash of `spec()`."""

    kind: str = "model"  # cache sub-directory

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        self.dir: Path | None = None
        self.from_cache = False

    def spec(self) -> dict[str, Any]:
        """What determines the trained artifact; by default the trial's config without test/tracking keys."""
        return self.setup.base_spec()

    @abstractmethod
    def train(self, out: Path) -> None:
        """Collect data within the budget, train, and save everything `load` needs into `out`."""

    @abstractmethod
    def load(self, path: Path) -> Robot:
        """The robot that acts with the artifact saved in `path`."""

    def fit(self) -> Robot:
        cache, spec = self.setup.cache, self.spec()
        self.from_cache = cache.entry(self.kind, spec) is not None  # the model itself (datasets hit the cache too)

        def load(path: Path) -> Robot:  # a verified entry that still cannot be loaded is rebuilt by the cache
            robot = self.load(path)
            self.dir = path
            self.logged_params()  # read them now: a corrupt one is found while the entry can be rebuilt
            self.curves()
            return robot

        return cache.get_or_build(self.kind, spec, self.train, load=load)

    def _json(self, name: str) -> dict:
        if self.dir is None or not (self.dir / name).exists():
            return {}
        return json.loads((self.dir / name).read_text())

    def logged_params(self) -> dict[str, float]:
        return self._json("learned.json")

    def curves(self) -> dict[str, list[float]]:
        return self._json("curves.json")

    def artifact_dir(self) -> Path | None:
        return self.dir


def write_json(path: Path, data: Mapping) -> None:
    """Small helper for `train`: learned.json / curves.json."""
    path.write_text(json.dumps(dict(data), indent=1, sort_keys=True))
