# The examples' folder and the command line, for every test of the Python
# module (ctest sets MECHSYNTH_EXAMPLES and MECHSYNTH_BIN, and PYTHONPATH to
# the package in the build tree).
import os
import pathlib

# One BLAS thread under torch's own threads (OpenBLAS with two under two is up to
# 10x slower); set before numpy and torch load it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
import pytest

import mechsynth

EXAMPLES = pathlib.Path(os.environ.get("MECHSYNTH_EXAMPLES", pathlib.Path(__file__).parents[2] / "examples"))
BIN = os.environ.get("MECHSYNTH_BIN", "mechsynth")


def ranges(model):
    lo = np.array([q["lower"] for q in model.parameters])
    hi = np.array([q["upper"] for q in model.parameters])
    return lo, hi


def inside(model, margin=0.02):
    """The nominal values moved `margin` of each range inside it (the paper's
    four-bar has xO2 on its lower bound)."""
    lo, hi = ranges(model)
    return np.clip(model.nominal, lo + margin * (hi - lo), hi - margin * (hi - lo))


def jansen_four_parameters():
    """Jansen's leg with the lengths j, b, k, c of its crank-side dyads as parameters."""
    text = (EXAMPLES / "jansen_leg.linkage").read_text()
    text = text.replace(
        "point C = intersect(A, 50, Z, 41.5, -1)",
        "param jl = 50 in [48, 52]\nparam bl = 41.5 in [40, 43]\nparam kl = 61.9 in [60, 63]\n"
        "param cl = 39.3 in [38, 40.5]\npoint C = intersect(A, jl, Z, bl, -1)")
    text = text.replace("point D = intersect(A, 61.9, Z, 39.3, 1)", "point D = intersect(A, kl, Z, cl, 1)")
    assert "jl, Z, bl" in text and "kl, Z, cl" in text
    return mechsynth.Model.from_text(text.replace("samples 721", "samples 181"), "jansen_leg4")


def free_slider_crank():
    """The free slider-crank with its eight physical parameters, at 201 samples over its 2 s."""
    text = (EXAMPLES / "slider_crank_dynamic.linkage").read_text()
    assert "samples 2001" in text
    return mechsynth.Model.from_text(text.replace("samples 2001", "samples 201"), "slider_crank_dynamic")


@pytest.fixture(scope="session")
def fourbar():
    return mechsynth.Model.load(str(EXAMPLES / "fourbar_paper.linkage"))
