# Bad input from Python raises a clear exception naming what was wrong,
# never a crash: a case a test.
import numpy as np
import pytest
import torch

import mechsynth
import mechsynth.torch as mt
from conftest import EXAMPLES


def test_a_wrong_number_of_parameters(fourbar):
    with pytest.raises(ValueError, match="expected 6 parameter values, got 5"):
        fourbar.simulate(fourbar.nominal[:5])


def test_a_matrix_where_a_vector_belongs(fourbar):
    with pytest.raises(ValueError, match="p must be one vector of 6 values, got 2 dimensions"):
        fourbar.simulate(np.tile(fourbar.nominal, (2, 1)))


def test_a_batch_of_the_wrong_shape(fourbar):
    with pytest.raises(ValueError, match="P must be an N x 6 array, got 1 dimensions"):
        fourbar.simulate_batch(fourbar.nominal)
    with pytest.raises(ValueError, match="expected 6 parameter values in row 0, got 7"):
        fourbar.simulate_batch(np.zeros((3, 7)))


def test_nan_and_infinity(fourbar):
    p = fourbar.nominal.copy()
    p[3] = np.nan
    with pytest.raises(ValueError, match="parameter 'yB' is nan"):
        fourbar.simulate(p)
    P = np.tile(fourbar.nominal, (4, 1))
    P[2, 0] = np.inf
    with pytest.raises(ValueError, match="parameter 'xA' in row 2 is inf"):
        fourbar.simulate_batch(P)


def test_a_parameter_out_of_its_range(fourbar):
    p = fourbar.nominal.copy()
    p[4] = 150.0
    with pytest.raises(ValueError, match=r"parameter 'xO2' = 150 is outside its range \[200, 340\]"):
        fourbar.simulate(p)
    with pytest.raises(ValueError, match=r"parameter 'xO2' = 150 in row 1 is outside its range"):
        fourbar.simulate_batch(np.stack([fourbar.nominal, p]))
    with pytest.raises(ValueError, match=r"parameter 'xO2' = 150 in row 0 is outside its range"):
        mt.trajectory(fourbar, torch.tensor(p))
    # where asked, a value outside the ranges runs as any other does
    assert fourbar.simulate(p, check_ranges=False).ok
    assert np.array_equal(mt.trajectory(fourbar, torch.tensor(p), check_ranges=False).numpy(),
                          fourbar.simulate(p, check_ranges=False).points)


def test_a_missing_file_and_an_unknown_parameter(fourbar):
    with pytest.raises(FileNotFoundError):
        mechsynth.Model.load(str(EXAMPLES / "missing.linkage"))
    with pytest.raises(ValueError, match="no parameter 'xb'; did you mean 'xB'"):
        fourbar.simulate(sensitivities=True, parameters=["xb"])


def test_bad_options(fourbar):
    with pytest.raises(ValueError, match="rtol and atol must be >= 0"):
        fourbar.simulate(rtol=-1.0)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        fourbar.simulate_batch(np.tile(fourbar.nominal, (2, 1)), threads=0)
    with pytest.raises(ValueError, match="output times must increase strictly"):
        fourbar.simulate(times=[0.0, 0.5, 0.5, 1.0])
    with pytest.raises(TypeError):
        fourbar.simulate("xA")


def test_the_layer_refuses_what_it_cannot_take(fourbar):
    with pytest.raises(TypeError, match="p must be a torch.Tensor"):
        mt.trajectory(fourbar, fourbar.nominal)
    with pytest.raises(ValueError, match=r"p must be \(P,\) or \(N, P\), got shape \(1, 1, 6\)"):
        mt.trajectory(fourbar, torch.zeros(1, 1, 6, dtype=torch.float64))
    with pytest.raises(ValueError, match="on_singular must be"):
        mt.trajectory(fourbar, torch.tensor(fourbar.nominal), on_singular="skip")
