# One run from Python against something independent: the four-bar's closed
# form (the coupler point from the crank angle and two circles), its
# derivatives by central differences of that closed form, and the command
# line's own CSV of the same model. Then the arrays' memory: views of the C++
# result that outlive the objects they came from.
import csv
import gc
import subprocess

import numpy as np
import pytest

import mechsynth
from conftest import BIN, EXAMPLES, inside


def fourbar_closed_form(p, t):
    """E(t) of the paper's four-bar at p = (xA, yA, xB, yB, xO2, yO2): the crank
    turns 30 deg/s from its initial angle, B stays on the assembly branch it
    starts on (the intersection nearest its last position)."""
    xA, yA, xB, yB, xO2, yO2 = p
    r1, theta0 = np.hypot(xA, yA), np.arctan2(yA, xA)
    coupler, rocker = np.hypot(xB - xA, yB - yA), np.hypot(xB - xO2, yB - yO2)
    O2, B = np.array([xO2, yO2]), np.array([xB, yB])
    E = []
    for ti in t:
        th = theta0 + np.radians(30.0) * ti
        A = r1 * np.array([np.cos(th), np.sin(th)])
        d = np.linalg.norm(O2 - A)
        a = (coupler**2 - rocker**2 + d**2) / (2 * d)
        h = np.sqrt(coupler**2 - a**2)
        u = (O2 - A) / d
        m = A + a * u
        candidates = [m + h * np.array([-u[1], u[0]]), m - h * np.array([-u[1], u[0]])]
        B = min(candidates, key=lambda c: np.linalg.norm(c - B))
        E.append((A + B) / 2)
    return np.array(E)


def test_the_fourbar_matches_its_closed_form_and_its_derivatives(fourbar):
    for seed in range(4):
        lo = np.array([q["lower"] for q in fourbar.parameters])
        hi = np.array([q["upper"] for q in fourbar.parameters])
        p = inside(fourbar) if seed == 0 else np.random.default_rng(seed).uniform(lo, hi)
        run = fourbar.simulate(p, sensitivities=True)
        if not run.ok:  # a draw that meets a dead centre: checked in the singular test
            continue
        E = fourbar_closed_form(p, run.t)
        assert np.abs(run.points[:, 0, :] - E).max() < 1e-6  # mm
        for k in range(len(p)):
            h = 1e-4
            dp = np.zeros_like(p)
            dp[k] = h
            fd = (fourbar_closed_form(p + dp, run.t) - fourbar_closed_form(p - dp, run.t)) / (2 * h)
            assert np.abs(run.jacobian[:, 0, :, k] - fd).max() < 1e-6 * max(1.0, np.abs(fd).max())


def test_a_run_matches_the_command_lines_csv(fourbar, tmp_path):
    out = tmp_path / "run.csv"
    subprocess.run([BIN, "simulate", str(EXAMPLES / "fourbar_paper.linkage"), "--sensitivities", "--csv", str(out)],
                   check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    run = fourbar.simulate(sensitivities=True)
    assert len(rows) == len(run.t) == 500
    want = np.array([[float(r["E.x"]), float(r["E.y"])] for r in rows])
    assert np.abs(run.points[:, 0, :] - want).max() < 1e-9
    dxB = np.array([[float(r["dE.x/dxB"]), float(r["dE.y/dxB"])] for r in rows])
    assert np.abs(run.jacobian[:, 0, :, 2] - dxB).max() < 1e-9


def test_a_dead_centre_stops_typed_with_its_time_and_cause(fourbar):
    p = np.array([q["lower"] + 0.4 * (q["upper"] - q["lower"]) for q in fourbar.parameters])
    run = fourbar.simulate(p)
    assert not run.ok and not run.stop
    assert run.stop.kind == mechsynth.StopKind.singular
    assert run.stop.reason == mechsynth.StopReason.singular_configuration
    assert 0.9 < run.stop.time < 0.95
    assert "dead centre" in run.stop.cause
    assert len(run.t) == run.points.shape[0] and run.t[-1] <= run.stop.time


def test_the_arrays_are_views_of_the_result_and_outlive_it():
    model = mechsynth.Model.load(str(EXAMPLES / "fourbar_paper.linkage"))
    run = model.simulate(sensitivities=True)
    points, jacobian, t = run.points, run.jacobian, run.t
    for a in (points, jacobian, t):
        assert not a.flags.owndata and a.base is not None
    # one block of memory: the jacobian is the C++ result's, written in place
    assert run.jacobian.__array_interface__["data"][0] == jacobian.__array_interface__["data"][0]
    assert np.shares_memory(run.points, points)
    copy = points.copy(), jacobian.copy(), t.copy()
    del run, model
    gc.collect()
    for _ in range(3):  # other runs reuse the freed memory, if any was freed
        mechsynth.Model.load(str(EXAMPLES / "fourbar_paper.linkage")).simulate(sensitivities=True)
    assert np.array_equal(points, copy[0]) and np.array_equal(jacobian, copy[1]) and np.array_equal(t, copy[2])


def test_a_simulator_reused_gives_the_same_run(fourbar):
    sim = mechsynth.Simulator(fourbar, sensitivities=True, parameters=["xB", "yO2"])
    a, b = sim.run(inside(fourbar)), sim.run(inside(fourbar))
    assert a.parameters == ["xB", "yO2"] and a.jacobian.shape == (500, 1, 2, 2)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.jacobian, b.jacobian)
    assert not np.shares_memory(a.points, b.points)


def test_tolerances_are_the_runs(fourbar):
    loose, tight = fourbar.simulate(rtol=1e-5), fourbar.simulate(rtol=1e-10)
    E = fourbar_closed_form(fourbar.nominal, tight.t)
    assert np.abs(tight.points[:, 0] - E).max() < np.abs(loose.points[:, 0] - E).max()
    assert np.abs(tight.points[:, 0] - E).max() < 1e-8
