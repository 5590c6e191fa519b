# Synthesis from Python: the same design the command line finds, the same
# numbers, from a CSV or from arrays, exact targets recovered, and the
# refusals of bad options naming what was wrong.
import json
import subprocess

import numpy as np
import pytest

import mechsynth
from conftest import BIN, EXAMPLES


@pytest.fixture(scope="module")
def target(tmp_path_factory):
    """The paper's four-bar at xA = 40, xO2 = 240, as simulate --csv writes it."""
    path = tmp_path_factory.mktemp("target") / "t40.csv"
    subprocess.run([BIN, "simulate", str(EXAMPLES / "fourbar_paper.linkage"), "--set", "xA=40", "--set", "xO2=240",
                    "--csv", str(path)], check=True, capture_output=True)
    return path


def test_a_local_fit_is_the_command_lines_to_the_last_bit(fourbar, target, tmp_path):
    out = tmp_path / "s.json"
    subprocess.run([BIN, "synth", str(EXAMPLES / "fourbar_paper.linkage"), "--target", str(target), "--method",
                    "local", "--vars", "xA", "xO2", "--json", str(out)], check=True, capture_output=True)
    cli = json.loads(out.read_text())
    r = mechsynth.synth(fourbar, target, method="local", vars=["xA", "xO2"])
    assert r.parameters == cli["parameters"] and r.rmse == cli["rmse_mm"]
    assert r.standard_errors == cli["standard_errors"] and r.simulator_calls == cli["simulator_calls"]
    assert abs(r.design["xA"] - 40) < 1e-6 and abs(r.design["xO2"] - 240) < 1e-6
    assert r.rmse < 1e-6 and r.termination == "target RMSE reached" and not r.singular


def test_arrays_are_the_csv(fourbar, target):
    run = fourbar.simulate(np.array([40, 120, 280, 120, 240, 40.0]))
    a = np.column_stack([run.t, run.points[:, 0, 0], run.points[:, 0, 1]])
    from_arrays = mechsynth.synth(fourbar, a, method="local", vars=["xA", "xO2"])
    from_csv = mechsynth.synth(fourbar, target, method="local", vars=["xA", "xO2"])
    assert abs(from_arrays.design["xA"] - from_csv.design["xA"]) < 1e-9


def test_the_hybrid_with_a_shipped_network_recovers_all_six(fourbar, target):
    r = mechsynth.synth(fourbar, target, network=EXAMPLES / "networks" / "lambda0.3.msnet")
    assert r.method == "hybrid" and r.rmse < 1e-4
    want = {"xA": 40, "yA": 120, "xB": 280, "yB": 120, "xO2": 240, "yO2": 40}
    assert max(abs(r.parameters[k] - v) for k, v in want.items()) < 1e-2
    assert set(r.standard_errors) == set(want)


def test_noise_leaves_a_fit_at_the_noises_level(fourbar):
    """A measured target: 0.05 mm of noise on each coordinate (0.071 mm per point), the fit near it, not below."""
    run = fourbar.simulate(np.array([40, 120, 280, 120, 240, 40.0]))
    noisy = run.points[:, 0, :] + np.random.default_rng(11).normal(0, 0.05, run.points[:, 0, :].shape)
    r = mechsynth.synth(fourbar, np.column_stack([run.t, noisy]), method="local", vars=["xA", "xO2"])
    assert 0.06 < r.rmse < 0.08
    assert abs(r.design["xA"] - 40) < 3 * r.standard_errors["xA"] + 1e-3


def test_bad_options_are_named(fourbar, target):
    with pytest.raises(ValueError, match="vars: no parameter 'xa'; did you mean 'xA'"):
        mechsynth.synth(fourbar, target, method="local", vars=["xa"])
    with pytest.raises(ValueError, match="bounds: the lower bound of 'xA' must be below its upper"):
        mechsynth.synth(fourbar, target, method="local", vars=["xA"], bounds={"xA": (50, 10)})
    with pytest.raises(ValueError, match="start: 'xA' is outside its bounds"):
        mechsynth.synth(fourbar, target, method="local", vars=["xA"], start={"xA": 500})
    with pytest.raises(ValueError, match="bounds: 'yB' is not a design variable"):
        mechsynth.synth(fourbar, target, method="local", vars=["xA"], bounds={"yB": (0, 1)})
    with pytest.raises(ValueError, match="unknown method 'newton'"):
        mechsynth.synth(fourbar, target, method="newton")
    with pytest.raises(ValueError, match=r"target must be an \(n, 3\) array"):
        mechsynth.synth(fourbar, np.zeros((5, 4)))
    with pytest.raises(mechsynth.LinkageError):
        mechsynth.synth(fourbar, EXAMPLES / "fourbar_paper.linkage")  # not a CSV


def test_compare_is_the_command_lines(fourbar, tmp_path):
    net = EXAMPLES / "networks" / "lambda0.3.msnet"
    c = mechsynth.compare(fourbar, ["local", ("hybrid", net)], cases=6, seed=4, threads=2)
    assert len(c.cases) == 6 and [s["label"] for s in c.stats] == ["local", "hybrid lambda0.3"]
    hybrid = c.stats[1]
    assert hybrid["rmse_median"] < 1e-4 and hybrid["singular"] == 0
    for case in c.cases:
        assert case["target"].shape == (500, 2) and len(case["truth"]) == 6
        assert case["results"]["hybrid lambda0.3"]["rmse"] < 1e-2
    assert "| hybrid lambda0.3 |" in c.report
    with pytest.raises(ValueError, match="'surrogate' needs a network"):
        mechsynth.compare(fourbar, ["surrogate"], cases=2)
