# A batch of runs on C++ threads: each set exactly its single run, whatever
# the threads, and a set that stops flagged with NaN past its stop.
import numpy as np

import mechsynth
from conftest import inside, ranges


def draws(model, n, seed):
    lo, hi = ranges(model)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, len(lo)))


def test_each_set_is_its_single_run_bit_for_bit(fourbar):
    P = draws(fourbar, 24, seed=3)
    one = fourbar.simulate_batch(P, threads=1, sensitivities=True)
    two = fourbar.simulate_batch(P, threads=2, sensitivities=True)
    assert one.points.shape == (24, 500, 1, 2) and one.jacobian.shape == (24, 500, 1, 2, 6)
    assert np.array_equal(one.points, two.points, equal_nan=True)
    assert np.array_equal(one.jacobian, two.jacobian, equal_nan=True)
    assert np.array_equal(one.ok, two.ok)
    for n in range(len(P)):
        run = fourbar.simulate(P[n], sensitivities=True)
        assert one.ok[n] == run.ok
        reached = len(run.t)
        assert np.array_equal(one.points[n, :reached], run.points)
        assert np.array_equal(one.jacobian[n, :reached], run.jacobian)
        assert np.isnan(one.points[n, reached:]).all()
        assert one.t_end[n] == run.stop.time
        assert one.causes[n] == run.stop.cause
        assert one.termination[n] == int(run.stop.kind)


def test_a_batch_flags_its_singular_sets(fourbar):
    P = draws(fourbar, 60, seed=5)
    b = fourbar.simulate_batch(P, threads=2)
    assert b.jacobian is None
    assert 0 < (~b.ok).sum() < len(P)  # these draws hold both kinds
    for n in np.flatnonzero(~b.ok):
        assert b.termination[n] == int(mechsynth.StopKind.singular)
        assert b.causes[n] != "" and np.isnan(b.points[n, -1]).all()
    assert np.isfinite(b.points[b.ok]).all()


def test_a_batch_at_the_free_slider_crank_keeps_its_physical_sensitivities():
    from conftest import free_slider_crank
    model = free_slider_crank()
    P = np.stack([model.nominal, inside(model, 0.3)])
    b = model.simulate_batch(P, threads=2, sensitivities=True, parameters=["k", "c"])
    assert b.parameters == ["k", "c"] and b.jacobian.shape == (2, 201, 2, 2, 2)
    run = model.simulate(P[1], sensitivities=True, parameters=["k", "c"])
    assert np.array_equal(b.jacobian[1], run.jacobian)
