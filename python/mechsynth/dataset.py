"""Dataset folders (`mechsynth dataset`) as numpy memory maps, several
folders as one: checked by the C++ reader exactly as `mechsynth train`
checks them (shapes, counts, finite values, every file's XXH3 checksum),
then mapped, never loaded whole.

    data = mechsynth.open_dataset("run_a", "run_b")
    P, X = data.batch(np.arange(64))   # (64, P) float64, (64, T, 2 outputs) float32
"""
import json
import pathlib

import numpy as np

from . import _mechsynth

__all__ = ["Dataset", "open_dataset"]


class Dataset:
    """Sets 0 .. len-1 of the folders in order: params (P values) and
    trajectories (T x 2 outputs, x then y) of each, and its set number."""

    def __init__(self, folders):
        self.folders = [pathlib.Path(f) for f in folders]
        self.parts = []
        for f in self.folders:
            self.parts.append({name: np.load(f / f"{name}.npy", mmap_mode="r")
                               for name in ("params", "trajectories", "index")})
        meta = json.loads((self.folders[0] / "meta.json").read_text())
        self.parameter_names = [p["name"] for p in meta["parameters"]]
        self.lower = np.array([p["lower"] for p in meta["parameters"]])
        self.upper = np.array([p["upper"] for p in meta["parameters"]])
        self.outputs = list(meta["outputs"])
        self.model_file = meta["model"]["file"]
        self._starts = np.cumsum([0] + [len(p["params"]) for p in self.parts])

    def __len__(self):
        return int(self._starts[-1])

    @property
    def params(self):
        """All sets' parameters (N x P): the map itself for one folder, else a copy."""
        return self._whole("params")

    @property
    def trajectories(self):
        """All sets' trajectories (N x T x 2 outputs): the map for one folder, else a copy."""
        return self._whole("trajectories")

    @property
    def index(self):
        return self._whole("index")

    def _whole(self, name):
        if len(self.parts) == 1:
            return self.parts[0][name]
        return np.concatenate([p[name] for p in self.parts])

    def batch(self, rows):
        """Rows `rows` (of 0 .. len-1) gathered: (params, trajectories) as arrays."""
        rows = np.asarray(rows, dtype=np.int64)
        if rows.size and (rows.min() < 0 or rows.max() >= len(self)):
            raise IndexError(f"rows must lie in 0 .. {len(self) - 1}")
        part = np.searchsorted(self._starts, rows, side="right") - 1
        P = np.empty((len(rows),) + self.parts[0]["params"].shape[1:], np.float64)
        X = np.empty((len(rows),) + self.parts[0]["trajectories"].shape[1:], np.float32)
        for k in np.unique(part):
            at = part == k
            local = rows[at] - self._starts[k]
            P[at] = self.parts[k]["params"][local]
            X[at] = self.parts[k]["trajectories"][local]
        return P, X


def open_dataset(*folders, check="full"):
    """The dataset folders as one Dataset; check "full" (every checksum, as
    `train` does) or "header" (sizes, shapes, counts, finite values)."""
    if not folders:
        raise ValueError("open_dataset needs at least one folder")
    if check not in ("full", "header"):
        raise ValueError(f"check must be 'full' or 'header', got {check!r}")
    for f in folders:
        if not pathlib.Path(f).is_dir():
            raise FileNotFoundError(2, f"no dataset folder '{f}'", str(f))
    _mechsynth._check_dataset([str(f) for f in folders], check == "full")
    return Dataset(folders)
