"""Synthesis from Python: mechsynth.synth(model, target, ...) finds the
design that follows a target as `mechsynth synth` does (the same objective,
methods and options; the C++ runs it with the GIL released)."""
import pathlib
import types

import numpy as np

from . import _mechsynth

__all__ = ["synth", "SynthesisResult", "compare", "Comparison"]


class SynthesisResult(types.SimpleNamespace):
    """method, algorithm, termination; parameters and design (name -> value),
    standard_errors (a timed fit's, from the exact Jacobian; None for a path or
    a singular design); rmse, sse, score [length, length^2], length_unit;
    singular, singular_cause; points, reached, instants (a path's);
    simulator_calls, wall_s; solutions (dicts, best first); report."""

    def __repr__(self):
        return self.report


def _target_arrays(model, target, timing):
    if isinstance(target, (str, bytes)) or hasattr(target, "__fspath__"):
        t, x, y, _ = _mechsynth._read_target(model, str(target))
        t, x, y = np.asarray(t), np.asarray(x), np.asarray(y)
    else:
        a = np.asarray(target, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] not in (2, 3):
            raise ValueError(f"target must be an (n, 3) array of t, x, y or an (n, 2) one of x, y; got shape {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError("target holds NaN or infinite values")
        t, x, y = (a[:, 0], a[:, 1], a[:, 2]) if a.shape[1] == 3 else (np.empty(0), a[:, 0], a[:, 1])
    if timing == "free":
        t = np.empty(0)
    elif timing == "given" and t.size == 0:
        raise ValueError("timing='given' needs the target's times (an (n, 3) array or a CSV with a column t)")
    elif timing not in ("given", "free", "auto"):
        raise ValueError(f"timing must be 'given', 'free' or 'auto', got {timing!r}")
    return list(t), list(x), list(y)


def synth(model, target, *, method=None, vars=None, bounds=None, start=None, network=None, index=None,
          timing="auto", tol=1e-9, algorithm="", max_evals=300, seed=1, solutions=1, stop_rmse=1e-7):
    """The design of `model` that follows `target`: a CSV file's path (as
    `synth --target` reads it) or an array, (n, 3) of t, x, y (timed) or
    (n, 2) of x, y (a path, its timing free). method: "surrogate", "local",
    "derivative-free", "global" or "hybrid"; default the hybrid with a
    network (a .msnet path) or a path index, else the global search. vars:
    the parameters to change (default all); bounds: {name: (lo, hi)}; start:
    {name: value} for the local methods. timing "free" fits the points as a
    path even where they carry times; "auto" takes what the target gives."""
    t, x, y = _target_arrays(model, target, timing)
    if method is None:
        method = "hybrid" if network or index else "global"
    d = _mechsynth._synthesise(model, t, x, y, method, vars, dict(bounds or {}), dict(start or {}),
                               str(network or ""), str(index or ""), tol, algorithm, max_evals, seed, solutions,
                               stop_rmse)
    return SynthesisResult(**d)


class Comparison(types.SimpleNamespace):
    """cases: per case its truth, target (T x 2), size and results by label
    (parameters, rmse, singular, simulator_calls, wall_s, termination);
    stats: per method its medians and shares (rmse_median, rmse_p90,
    rmse_max, under_0.01, under_1, singular, param_error_median,
    calls_median, ms_median, ...); report: the table people read."""

    def __repr__(self):
        return self.report


def _method(m):
    if isinstance(m, str):
        return (m, m, "")
    if len(m) == 2:  # (method, network)
        return (f"{m[0]} {pathlib.Path(m[1]).stem}", m[0], str(m[1]))
    label, method, network = m
    return (label, method, str(network or ""))


def compare(model, methods=("local",), *, cases=100, seed=1, threads=2, noise=0.0, noise_relative=False,
            free_points=0, max_evals=300):
    """The paper's protocol, as `mechsynth compare` runs it: `cases` seeded
    random non-singular cases of the model, every method asked for each. A
    method is a name ("local", "global", ...), a (method, network file) pair
    or a (label, method, network file) triple."""
    d = _mechsynth._compare(model, [_method(m) for m in methods], cases, seed, threads, noise, noise_relative,
                            free_points, max_evals)
    lines = [f"{len(d['cases'])} cases, seed {seed}" + (f", noise {noise}" if noise else ""),
             "| method | median RMSE | p90 RMSE | RMSE < 0.01 | singular | median calls | median ms |",
             "|---|---|---|---|---|---|---|"]
    for s in d["stats"]:
        lines.append(f"| {s['label']} | {s['rmse_median']:.3g} | {s['rmse_p90']:.3g} | {s['under_0.01']:.0%} | "
                     f"{s['singular']:.0%} | {s['calls_median']:.0f} | {s['ms_median']:.3g} |")
    return Comparison(cases=d["cases"], stats=d["stats"], report="\n".join(lines))
