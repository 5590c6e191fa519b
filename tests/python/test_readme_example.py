# The README's Python example runs as written, from the checkout, and its
# gradient is the jacobian's contraction with the points (d sum x^2 = 2 x J).
import pathlib
import re

import numpy as np

ROOT = pathlib.Path(__file__).parents[2]


def test_the_readme_example_runs_as_written(monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(ROOT)
    scope = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)
    model, p = scope["model"], scope["p"]
    run = model.simulate(p.detach().numpy(), sensitivities=True)
    want = 2 * np.einsum("tkc,tkcp->p", run.points, run.jacobian)
    assert np.allclose(p.grad.numpy(), want, rtol=1e-12, atol=0)
