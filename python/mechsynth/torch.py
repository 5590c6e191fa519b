"""A mechsynth run as a PyTorch layer: trajectory(model, p) is the output
points of the model at each parameter set of p, and its gradient is the
sensitivities IDAS computed in the same forward run, times the incoming
gradient: the backward pass solves nothing (as PyBaMM's IDAKLU layer and
nimblephysics do).

    import mechsynth, mechsynth.torch
    points = mechsynth.torch.trajectory(model, p)   # p: (P,) or (N, P), float64 or float32
    loss = ((points - target) ** 2).mean(); loss.backward()
"""
import numpy as np
import torch

__all__ = ["trajectory", "Trajectory"]


class Trajectory(torch.autograd.Function):
    """forward(ctx, p, model, threads, rtol, atol, on_singular, check_ranges): (N, T, K, 2) points."""

    @staticmethod
    def forward(ctx, p, model, threads, rtol, atol, on_singular, check_ranges):
        P = np.ascontiguousarray(p.detach().cpu().numpy(), dtype=np.float64)
        batch = model.simulate_batch(P, threads=threads, sensitivities=True, rtol=rtol, atol=atol,
                                     check_ranges=check_ranges)
        if not batch.ok.all():
            bad = np.flatnonzero(~batch.ok)
            if on_singular == "raise":
                n = int(bad[0])
                raise RuntimeError(
                    f"mechsynth: {len(bad)} of {len(P)} parameter sets did not complete; set {n} stopped at "
                    f"t = {batch.t_end[n]:.6g} s: {batch.causes[n]}")
            # on_singular == "nan": their points stay NaN past the stop, their gradients are zero
            batch.jacobian[bad] = 0.0
        ctx.save_for_backward(torch.from_numpy(batch.jacobian))
        ctx.dtype = p.dtype
        return torch.from_numpy(batch.points).to(device=p.device, dtype=p.dtype)

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad_points):
        (J,) = ctx.saved_tensors  # (N, T, K, 2, P)
        g = grad_points.to(dtype=torch.float64, device="cpu")
        g = torch.nan_to_num(g, nan=0.0)
        grad_p = torch.einsum("ntkcp,ntkc->np", J, g)
        return grad_p.to(device=grad_points.device, dtype=ctx.dtype), None, None, None, None, None, None


def trajectory(model, p, *, threads=1, rtol=0.0, atol=0.0, on_singular="raise", check_ranges=True):
    """The output points of `model` at parameters p: (T, K, 2) for p of shape
    (P,), (N, T, K, 2) for (N, P). Differentiable in p; the sets run on
    `threads` C++ threads. A set that does not complete raises RuntimeError
    (on_singular="raise") or leaves NaN past its stop and a zero gradient
    (on_singular="nan"). A value outside its parameter's range raises
    ValueError unless check_ranges=False (a network's prediction may stray
    outside them, and the model still runs there)."""
    if on_singular not in ("raise", "nan"):
        raise ValueError(f"on_singular must be 'raise' or 'nan', got {on_singular!r}")
    if not isinstance(p, torch.Tensor):
        raise TypeError(f"p must be a torch.Tensor, got {type(p).__name__}")
    if p.dim() not in (1, 2):
        raise ValueError(f"p must be (P,) or (N, P), got shape {tuple(p.shape)}")
    single = p.dim() == 1
    points = Trajectory.apply(p.unsqueeze(0) if single else p, model, threads, rtol, atol, on_singular, check_ranges)
    return points[0] if single else points
