# mechsynth.torch.trajectory as a PyTorch layer: torch's own gradcheck in
# float64 through it for three models (tight IDAS tolerances), batches, and
# float32. gradcheck runs on scaled coordinates, p = p0 + (range width) u and
# points / (the model's extent), so that one absolute tolerance fits every
# parameter and unit: its central differences (eps 1e-4 of each range) stay
# within 1e-4 of the layer's gradients, whose largest entries are about 1-10.
import numpy as np
import pytest
import torch

import mechsynth.torch as mt
from conftest import free_slider_crank, inside, jansen_four_parameters, ranges


def scaled(model, p0, rtol):
    lo, hi = ranges(model)
    width, p0 = torch.tensor(hi - lo), torch.tensor(p0)
    extent = float(np.abs(model.simulate(p0.numpy()).points).max())
    return lambda u: mt.trajectory(model, p0 + width * u, rtol=rtol) / extent


@pytest.mark.parametrize("name", ["fourbar_paper", "slider_crank_dynamic", "jansen_leg4"])
def test_gradcheck_in_float64(name, fourbar):
    model = {"fourbar_paper": lambda: fourbar, "slider_crank_dynamic": free_slider_crank,
             "jansen_leg4": jansen_four_parameters}[name]()
    f = scaled(model, inside(model), rtol=1e-11)
    u = torch.zeros(len(model.nominal), dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(f, (u,), eps=1e-4, atol=1e-4, rtol=1e-4)


def test_gradcheck_fails_on_a_gradient_off_by_one_percent(fourbar):
    """The check above can fail: the same gradcheck on the same layer with its backward 1 % off."""
    f = scaled(fourbar, inside(fourbar), rtol=1e-11)

    class Off(torch.autograd.Function):
        @staticmethod
        def forward(ctx, u):
            ctx.save_for_backward(u)
            return f(u.detach())

        @staticmethod
        def backward(ctx, g):
            (u,) = ctx.saved_tensors
            with torch.enable_grad():
                v = u.detach().requires_grad_()
                (grad,) = torch.autograd.grad(f(v), v, g)
            return 1.01 * grad

    u = torch.zeros(6, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(f, (u,), eps=1e-4, atol=1e-4, rtol=1e-4)
    assert not torch.autograd.gradcheck(Off.apply, (u,), eps=1e-4, atol=1e-4, rtol=1e-4, raise_exception=False)


def test_a_batch_is_its_single_sets_and_float32_follows_the_input(fourbar):
    P = torch.tensor(np.stack([inside(fourbar), inside(fourbar, 0.1)]), requires_grad=True)
    points = mt.trajectory(fourbar, P, threads=2)
    assert points.shape == (2, 500, 1, 2) and points.dtype == torch.float64
    points.sum().backward()
    for n in range(2):
        p = P[n].detach().clone().requires_grad_()
        single = mt.trajectory(fourbar, p)
        assert torch.equal(single, points[n].detach())
        single.sum().backward()
        assert torch.equal(p.grad, P.grad[n])
    p32 = P[0].detach().float().requires_grad_()
    out32 = mt.trajectory(fourbar, p32)
    assert out32.dtype == torch.float32
    out32.sum().backward()
    assert p32.grad.dtype == torch.float32
    assert torch.allclose(p32.grad.double(), P.grad[0], rtol=1e-5)


def test_a_singular_set_raises_or_leaves_nan_and_no_gradient(fourbar):
    lo, hi = ranges(fourbar)
    bad = torch.tensor(lo + 0.4 * (hi - lo))
    P = torch.stack([torch.tensor(inside(fourbar)), bad]).requires_grad_()
    with pytest.raises(RuntimeError, match="1 of 2 parameter sets did not complete; set 1 stopped at t = 0.9"):
        mt.trajectory(fourbar, P)
    points = mt.trajectory(fourbar, P, on_singular="nan")
    assert torch.isnan(points[1, -1]).all() and torch.isfinite(points[0]).all()
    torch.nansum(points).backward()
    assert torch.isfinite(P.grad).all() and P.grad[0].abs().sum() > 0
