"""The Python binding's cost, each figure beside its baseline measured in the
same run (`cmake --build build --target bench_python`):

1. one call through the binding (Simulator.run, the result's points and
   jacobian taken as numpy arrays) against the same C++ call timed in C++
   alone (Simulator::run into a new result), the paper's four-bar with its
   six sensitivities; the two alternate in rounds, and the overhead is the
   difference of their medians;
2. simulate_batch over the sets of a `mechsynth dataset` run, on the same
   threads at the dataset's tolerance, against that run's own rate (its
   sets per second of wall time, run.json), on Whitworth's quick-return
   (six parameters, every set of its ranges completes, so both do the same
   runs).
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import mechsynth


def call_overhead(model, rounds, runs):
    sim = mechsynth.Simulator(model, sensitivities=True)
    p = model.nominal
    python, cpp = [], []
    for _ in range(rounds):
        for _ in range(runs):
            start = time.perf_counter()
            r = sim.run(p)
            r.points, r.jacobian
            python.append(time.perf_counter() - start)
        cpp.extend(sim._cpp_seconds(p, runs))
    py_us, cpp_us = statistics.median(python) * 1e6, statistics.median(cpp) * 1e6
    print(f"one call, the paper's four-bar with 6 sensitivities: binding {py_us:.2f} us, C++ {cpp_us:.2f} us, "
          f"overhead {py_us - cpp_us:.2f} us (ratio {py_us / cpp_us:.3f}; target: overhead <= 10 us)")
    return py_us - cpp_us


def batch_throughput(bin_path, linkage, sets, threads):
    model = mechsynth.Model.load(linkage)
    with tempfile.TemporaryDirectory() as folder:
        subprocess.run([bin_path, "dataset", linkage, "--random", str(sets), "--seed", "7", "--threads", str(threads),
                        "--out", folder, "--no-progress"], check=True, capture_output=True)
        wall = json.loads((pathlib.Path(folder) / "run.json").read_text())["wall_s"]
        requested = json.loads((pathlib.Path(folder) / "meta.json").read_text())["counts"]["requested"]
        P = np.load(pathlib.Path(folder) / "params.npy")
        stored = np.load(pathlib.Path(folder) / "trajectories.npy")
    if len(P) != requested:
        raise SystemExit(f"{linkage}: {requested - len(P)} of its sets are singular; the batch needs every set")
    dataset_rate = requested / wall
    start = time.perf_counter()
    batch = model.simulate_batch(P, threads=threads, rtol=3e-7)  # the dataset's tolerance
    batch_rate = len(P) / (time.perf_counter() - start)
    same = np.abs(batch.points.reshape(stored.shape).astype(np.float32) - stored).max()
    print(f"simulate_batch, {len(P)} sets of {pathlib.Path(linkage).name} on {threads} threads: {batch_rate:.0f} sets/s, "
          f"mechsynth dataset {dataset_rate:.0f} sets/s (ratio {batch_rate / dataset_rate:.3f}; target >= 0.9); "
          f"its float32 points {same:g} from the dataset's")
    return batch_rate / dataset_rate


def main():
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--bin", required=True, help="the mechsynth command line")
    a.add_argument("--examples", required=True, help="the examples' folder")
    a.add_argument("--sets", type=int, default=10000)
    a.add_argument("--threads", type=int, default=2)
    a.add_argument("--rounds", type=int, default=20)
    o = a.parse_args()
    linkage = str(pathlib.Path(o.examples) / "fourbar_paper.linkage")
    call_overhead(mechsynth.Model.load(linkage), o.rounds, 100)
    batch_throughput(o.bin, str(pathlib.Path(o.examples) / "whitworth_quick_return.linkage"), o.sets, o.threads)


if __name__ == "__main__":
    sys.exit(main())
