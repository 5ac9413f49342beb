"""A dataset of executed interaction steps (never plans), grouped into episodes; saved as versioned .npz.

Row i is one executed time step: the states before it (x_R, x_H, trucks) and the controls both cars
executed (u_R, u_H), with its episode id and time index. `n_samples` counts these rows. T-step segments
(IRL, black-box targets) and action histories are cut from consecutive rows of one episode.
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

SCHEMA_VERSION = 1
_WIDTHS = {"x_R": (4,), "x_H": (4,), "u_R": (2,), "u_H": (2,), "episode": (), "t": ()}


class DatasetError(ValueError):
    """A dataset file that cannot be read as this schema (message names the file)."""


@dataclass
class Dataset:
    """Executed steps: x_R, x_H (N, 4), trucks (N, M, 3), u_R, u_H (N, 2), episode and t (N,) ints."""

    x_R: np.ndarray
    x_H: np.ndarray
    trucks: np.ndarray
    u_R: np.ndarray
    u_H: np.ndarray
    episode: np.ndarray
    t: np.ndarray
    kind: str = "interaction"

    def __len__(self) -> int:
        return len(self.t)

    @staticmethod
    def empty(n_trucks: int = 0, kind: str = "empty") -> Dataset:
        z = np.zeros
        return Dataset(z((0, 4)), z((0, 4)), z((0, n_trucks, 3)), z((0, 2)), z((0, 2)), z(0, dtype=np.int64),
                       z(0, dtype=np.int64), kind)

    @staticmethod
    def concat(parts: list[Dataset], kind: str | None = None) -> Dataset:
        """Rows of all parts in order; episode ids renumbered so episodes of different parts never merge."""
        parts = [p for p in parts if len(p)] or parts[:1]
        if not parts:
            raise ValueError("Dataset.concat needs at least one dataset")
        offset, eps = 0, []
        for p in parts:
            eps.append(p.episode + offset)
            offset += int(p.episode.max()) + 1 if len(p) else 0
        arrays = {f: np.concatenate([getattr(p, f) for p in parts]) for f in ("x_R", "x_H", "trucks", "u_R", "u_H", "t")}
        return Dataset(episode=np.concatenate(eps), kind=kind or "+".join(dict.fromkeys(p.kind for p in parts)), **arrays)

    def take(self, n: int) -> Dataset:
        """The first n rows (collectors run whole episodes and keep exactly the budget)."""
        if n > len(self):
            raise ValueError(f"dataset has {len(self)} steps, {n} requested")
        return Dataset(*(getattr(self, f.name)[:n] for f in fields(self) if f.name != "kind"), kind=self.kind)

    def segment_starts(self, horizon: int) -> np.ndarray:
        """Rows i where rows i..i+horizon-1 are consecutive steps of one episode (full T-step segments)."""
        n = len(self)
        if n < horizon:
            return np.zeros(0, dtype=np.int64)
        idx = np.arange(n - horizon + 1)
        last = idx + horizon - 1
        ok = (self.episode[last] == self.episode[idx]) & (self.t[last] - self.t[idx] == horizon - 1)
        return idx[ok]

    def window(self, starts: np.ndarray, horizon: int, field: str) -> np.ndarray:
        """Field values of rows starts + 0..horizon-1: (len(starts), horizon, ...)."""
        return getattr(self, field)[starts[:, None] + np.arange(horizon)]

    def history(self, rows: np.ndarray, length: int, field: str) -> np.ndarray:
        """The `length` executed values of `field` before each row, oldest first; zeros before the episode began."""
        out = np.zeros((len(rows), length, *getattr(self, field).shape[1:]))
        for k in range(1, length + 1):
            prev = rows - k
            ok = (prev >= 0) & (self.t[rows] - k >= 0)
            ok[ok] &= self.episode[prev[ok]] == self.episode[rows[ok]]
            out[ok, length - k] = getattr(self, field)[prev[ok]]
        return out

    # ------------------------------------------------------------------ files
    def save(self, path: str | os.PathLike) -> None:
        arrays = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "kind"}
        np.savez(path, schema_version=np.int64(SCHEMA_VERSION), kind=np.str_(self.kind), **arrays)

    @staticmethod
    def load(path: str | os.PathLike) -> Dataset:
        """Read a dataset; a missing, corrupt or other-schema file raises DatasetError naming it."""
        p = Path(path)
        try:
            with np.load(p, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
            raise DatasetError(f"{p}: not a readable hri_bench dataset ({type(e).__name__}: {e})") from None
        version = data.get("schema_version")
        if version is None or int(version) != SCHEMA_VERSION:
            raise DatasetError(f"{p}: dataset schema version {None if version is None else int(version)}, "
                               f"this hri_bench reads version {SCHEMA_VERSION}")
        missing = [f.name for f in fields(Dataset) if f.name not in data]
        if missing:
            raise DatasetError(f"{p}: dataset lacks array(s) {missing}")
        extra = sorted(set(data) - {f.name for f in fields(Dataset)} - {"schema_version"})
        if extra:
            raise DatasetError(f"{p}: dataset has unexpected array(s) {extra} for schema version {SCHEMA_VERSION}")
        n = len(data["t"])
        for name, width in {**_WIDTHS, "trucks": (*data["trucks"].shape[1:2], 3)}.items():
            a = data[name]
            if a.shape != (n, *width) or (a.dtype.kind == "f" and not np.isfinite(a).all()):
                raise DatasetError(f"{p}: dataset array {name} has shape {a.shape} or non-finite values "
                                   f"(expected ({n}, {', '.join(map(str, width))}))")
        ds = Dataset(**{k: data[k] for k in data if k not in ("schema_version",)})
        ds.kind = str(ds.kind)
        return ds
