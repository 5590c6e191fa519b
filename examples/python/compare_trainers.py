"""The PyTorch PINN (pinn_fourbar.py) beside `mechsynth train` on the same
data, epochs and options, three seeds each: the last epoch's validation
trajectory RMSE (mean and median over 256 validation sets, mm) and the
training samples per second; and, where the peers are at hand, the
PyTorch peer's own training rate of the bare network (no physics term),
run as its notes say.

    mechsynth dataset examples/fourbar_paper.linkage --random 20000 --seed 1 --out data
    PYTHONPATH=build/python /usr/bin/python3 examples/python/compare_trainers.py data \\
        --bin build/apps/mechsynth --lambda 0.3 --epochs 5 --threads 2
"""
import os

# One BLAS thread under torch's own threads (OpenBLAS with two under two is up to
# 10x slower, the PyTorch peer's notes measured); set before numpy and torch load it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import csv
import json
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

import pinn_fourbar

PEER = pathlib.Path(__file__).resolve().parents[3] / "shared" / "peers" / "torch_paper_net.py"


def cpp_run(o, seed, folder):
    net = folder / f"cpp_{seed}.msnet"
    subprocess.run([o.bin, "train", *o.data, "--lambda", str(o.lam), "--epochs", str(o.epochs), "--seed", str(seed),
                    "--threads", str(o.threads), "--out", str(net), "--no-progress"], check=True,
                   capture_output=True)
    with open(f"{net}.epochs.csv") as f:
        last = list(csv.DictReader(f))[-1]
    return {k: float(last[k]) for k in ("val_rmse_mm", "val_rmse_median_mm", "samples_per_s")}


def torch_run(o, seed):
    last = pinn_fourbar.train(pinn_fourbar.main_options(
        [*o.data, "--lambda", str(o.lam), "--epochs", str(o.epochs), "--seed", str(seed), "--threads",
         str(o.threads)]))[-1]
    return {k: last[k] for k in ("val_rmse_mm", "val_rmse_median_mm", "samples_per_s")}


def peer_rate(threads):
    """The peer's batch-64 training rate [samples/s], or None where the peer or OpenBLAS is missing."""
    openblas = "/usr/lib/x86_64-linux-gnu/openblas-pthread"
    if not PEER.exists() or not os.path.isdir(openblas):
        return None
    env = dict(os.environ, LD_LIBRARY_PATH=openblas, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, str(PEER), "--threads", str(threads)], env=env, check=True,
                         capture_output=True, text=True).stdout
    m = re.search(r"train bs=\s*64:\s*([0-9.]+) samples/s", out)
    return float(m.group(1)) if m else None


def row(name, runs):
    r = [x["val_rmse_mm"] for x in runs]
    rate = statistics.median(x["samples_per_s"] for x in runs)
    return (f"| {name} | {' / '.join(f'{v:.3f}' for v in r)} | {statistics.mean(r):.3f} | {min(r):.3f}-{max(r):.3f} "
            f"| {statistics.median(x['val_rmse_median_mm'] for x in runs):.3f} | {rate:.0f} |")


def main():
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("data", nargs="+")
    a.add_argument("--bin", required=True, help="the mechsynth command line")
    a.add_argument("--lambda", dest="lam", type=float, default=0.3)
    a.add_argument("--epochs", type=int, default=5)
    a.add_argument("--threads", type=int, default=2)
    a.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    a.add_argument("--json", help="write every run's figures here")
    o = a.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        cpp = [cpp_run(o, s, pathlib.Path(folder)) for s in o.seeds]
    py = [torch_run(o, s) for s in o.seeds]
    print(f"lambda {o.lam}, {o.epochs} epochs, {o.threads} threads, seeds {o.seeds}; last epoch's validation RMSE [mm]")
    print("| trainer | RMSE per seed | mean | spread | median RMSE | samples/s |\n|---|---|---|---|---|---|")
    print(row("mechsynth train (C++)", cpp))
    print(row("PyTorch + mechsynth.torch", py))
    spread = lambda runs: max(x["val_rmse_mm"] for x in runs) - min(x["val_rmse_mm"] for x in runs)  # noqa: E731
    gap = abs(statistics.mean(x["val_rmse_mm"] for x in py) - statistics.mean(x["val_rmse_mm"] for x in cpp))
    inside = gap <= max(spread(cpp), spread(py))
    peer = peer_rate(o.threads)
    print(f"the means {gap:.3f} mm apart, the seeds' spread {max(spread(cpp), spread(py)):.3f} mm: "
          f"{'within' if inside else 'outside'} it; "
          f"the PyTorch peer's bare network (no physics), batch 64: "
          f"{f'{peer:.0f} samples/s' if peer else 'not run (peer or OpenBLAS missing)'}")
    if o.json:
        pathlib.Path(o.json).write_text(json.dumps({"cpp": cpp, "torch": py, "peer_samples_per_s": peer}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
