"""The paper's physics-informed inverse network, trained in PyTorch with
mechsynth as its physics term: a `mechsynth dataset` folder in, the network
of the paper (SeparableConv1D -> MaxPool1D -> GRU 64 -> GRU 16 -> Dense, 22,960
weights) in torch.nn, and the loss

    L = (1 - lambda) L_data + lambda L_physics,
    L_data    = mean_i sum_j (a_ij - u_ij)^2                (normalised parameters)
    L_physics = mean_i mean_k |E_ik - Ehat_ik|^2 / s^2      (s: the length scale)

where Ehat = mechsynth.torch.trajectory(model, p(u)) is IDAS's run at the
predicted parameters and its gradient the run's own sensitivities. A
prediction the engine cannot carry through (a dead centre) falls back to its
data term, as `mechsynth train` does; the epochs print how many.

    mechsynth dataset examples/fourbar_paper.linkage --random 20000 --seed 1 --out data
    PYTHONPATH=build/python /usr/bin/python3 examples/python/pinn_fourbar.py data --lambda 0.3 --epochs 5

The same options as `mechsynth train` (its defaults: batch 64, Adam 1e-3,
10 % validation, the trajectory RMSE on 256 validation sets, s = 40 mm, the
physics term at rtol 1e-6), so the two can be set side by side
(compare_trainers.py does).
"""
import os

# One BLAS thread under torch's own threads (OpenBLAS with two under two is up to
# 10x slower, the PyTorch peer's notes measured); set before numpy and torch load it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import pathlib
import sys
import time

import numpy as np
import torch
from torch import nn

import mechsynth
import mechsynth.torch as mt


class SeparableConv1d(nn.Module):
    """Keras' SeparableConv1D: a depthwise convolution (multiplier 1, no bias)
    then a pointwise one with bias, 'valid' padding."""

    def __init__(self, channels, filters, kernel):
        super().__init__()
        self.depthwise = nn.Conv1d(channels, channels, kernel, groups=channels, bias=False)
        self.pointwise = nn.Conv1d(channels, filters, 1)

    def forward(self, x):
        return self.pointwise(self.depthwise(x))


class PaperNetwork(nn.Module):
    """Trajectory (N, T, 2), normalised, to the P parameters normalised to [0, 1]."""

    def __init__(self, parameters, filters=32, kernel=5):
        super().__init__()
        self.conv = SeparableConv1d(2, filters, kernel)
        self.pool = nn.MaxPool1d(2)
        self.gru1 = nn.GRU(filters, 64, batch_first=True)  # PyTorch's GRU is Keras' reset_after form
        self.gru2 = nn.GRU(64, 16, batch_first=True)
        self.dense = nn.Linear(16, parameters)

    def forward(self, x):
        h = self.pool(torch.relu(self.conv(x.transpose(1, 2)))).transpose(1, 2)
        h, _ = self.gru1(h)
        _, last = self.gru2(h)
        return self.dense(last[0])


def losses(net, model, X, U, target, lower, width, o):
    """Per-sample data and physics losses of a batch (target: its trajectories
    in the model's unit), and which predictions ran."""
    u = net(X)
    data = ((u - U) ** 2).sum(1)
    if o.lam == 0:
        return data, torch.zeros_like(data), torch.ones_like(data, dtype=torch.bool)
    p = lower + width * u.double()
    E = mt.trajectory(model, p, threads=o.threads, rtol=o.physics_tol, on_singular="nan", check_ranges=False)
    valid = torch.isfinite(E).flatten(1).all(1)
    physics = torch.nan_to_num(((E[:, :, 0, :] - target) ** 2).sum(2).mean(1) / o.length_scale**2, nan=0.0)
    return data, physics.float(), valid


def validation_rmse(net, model, X, T, lower, width, o):
    """Mean and median trajectory RMSE [mm] over the predictions that run, and how many did not."""
    with torch.no_grad():
        p = (lower + width * net(X).double()).numpy()
    runs = model.simulate_batch(p, threads=o.threads, rtol=o.physics_tol, check_ranges=False)
    rmse = np.sqrt(((runs.points[:, :, 0, :] - T) ** 2).sum(2).mean(1))[runs.ok]
    return float(rmse.mean()), float(np.median(rmse)), int((~runs.ok).sum())


def train(o):
    torch.manual_seed(o.seed)
    torch.set_num_threads(o.threads)
    data = mechsynth.open_dataset(*o.data)
    model = mechsynth.Model.load(o.model or data.model_file)
    P, X = data.params, data.trajectories
    n = len(data)
    order = np.random.default_rng(o.seed).permutation(n)
    nval = int(round(o.validation * n))
    val, trn = order[:nval], order[nval:]
    # the input normalised per channel over the training split, as the C++ trainer does
    mean = X[trn].reshape(-1, 2).astype(np.float64).mean(0)
    std = X[trn].reshape(-1, 2).astype(np.float64).std(0)
    lower, width = torch.tensor(data.lower), torch.tensor(data.upper - data.lower)
    norm = lambda rows: torch.from_numpy(((X[rows] - mean) / std).astype(np.float32))  # noqa: E731
    unit = lambda rows: torch.from_numpy(((P[rows] - data.lower) / (data.upper - data.lower)).astype(np.float32))  # noqa: E731
    net = PaperNetwork(P.shape[1])
    optimiser = torch.optim.Adam(net.parameters(), lr=o.lr, eps=1e-7)
    rmse_rows = val[: o.rmse_samples]
    history = []
    for epoch in range(1, o.epochs + 1):
        shuffled = np.random.default_rng([o.seed, epoch]).permutation(trn)
        start, invalid, totals = time.perf_counter(), 0, np.zeros(3)
        for b in range(0, len(shuffled), o.batch):
            rows = np.sort(shuffled[b: b + o.batch])
            target = torch.from_numpy(X[rows].astype(np.float64))
            d, ph, valid = losses(net, model, norm(rows), unit(rows), target, lower, width, o)
            per_sample = torch.where(valid, (1 - o.lam) * d + o.lam * ph, d)
            loss = per_sample.mean()
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            invalid += int((~valid).sum())
            totals += [float(d.mean()), float(ph[valid].mean()) if valid.any() else 0.0, float(loss)]
        seconds = time.perf_counter() - start
        batches = -(-len(shuffled) // o.batch)
        rmse, median, val_invalid = validation_rmse(net, model, norm(rmse_rows), X[rmse_rows], lower, width, o)
        row = {"epoch": epoch, "data": totals[0] / batches, "physics": totals[1] / batches,
               "total": totals[2] / batches, "invalid": invalid, "val_rmse_mm": rmse, "val_rmse_median_mm": median,
               "val_invalid": val_invalid, "train_s": seconds, "samples_per_s": len(shuffled) / seconds}
        history.append(row)
        print(f"epoch {epoch}: loss {row['total']:.4g} (data {row['data']:.4g}, physics {row['physics']:.4g}, "
              f"{invalid} invalid), validation RMSE {rmse:.3f} mm (median {median:.3f}), "
              f"{row['samples_per_s']:.0f} samples/s", file=sys.stderr)
    return history


def main_options(argv=None):
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("data", nargs="+", help="dataset folders (mechsynth dataset), read as one")
    a.add_argument("--model", help="the linkage file (default: the one the dataset names)")
    a.add_argument("--lambda", dest="lam", type=float, default=0.3)
    a.add_argument("--epochs", type=int, default=10)
    a.add_argument("--batch", type=int, default=64)
    a.add_argument("--lr", type=float, default=1e-3)
    a.add_argument("--seed", type=int, default=1)
    a.add_argument("--threads", type=int, default=1)
    a.add_argument("--validation", type=float, default=0.1)
    a.add_argument("--rmse-samples", type=int, default=256)
    a.add_argument("--length-scale", type=float, default=40.0)
    a.add_argument("--physics-tol", type=float, default=1e-6)
    a.add_argument("--json", help="write the epochs' history here")
    o = a.parse_args(argv)
    if not 0 <= o.lam <= 1:
        a.error("--lambda must lie in [0, 1]")
    return o


def main(argv=None):
    o = main_options(argv)
    history = train(o)
    if o.json:
        pathlib.Path(o.json).write_text(json.dumps(history, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
