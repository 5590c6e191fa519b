# The PyTorch PINN example (examples/python/pinn_fourbar.py) runs as a reader
# runs it: the paper's network in torch.nn has the paper's 22,960 weights,
# and two epochs on a small dataset lower the validation trajectory RMSE.
import subprocess
import sys

import pytest

from conftest import BIN, EXAMPLES

sys.path.insert(0, str(EXAMPLES / "python"))
import pinn_fourbar  # noqa: E402


def test_the_network_is_the_papers():
    net = pinn_fourbar.PaperNetwork(6)
    assert sum(p.numel() for p in net.parameters()) == 22960


@pytest.mark.parametrize("lam", [0.0, 0.3])
def test_two_epochs_lower_the_validation_rmse(lam, tmp_path):
    data = tmp_path / "data"
    subprocess.run([BIN, "dataset", str(EXAMPLES / "fourbar_paper.linkage"), "--random", "1200", "--seed", "3",
                    "--out", str(data), "--no-progress"], check=True, capture_output=True)
    history = pinn_fourbar.train(pinn_fourbar.main_options(
        [str(data), "--lambda", str(lam), "--epochs", "2", "--seed", "2", "--rmse-samples", "64", "--threads", "2"]))
    assert len(history) == 2
    first, last = history[0]["val_rmse_mm"], history[1]["val_rmse_mm"]
    assert 0 < last < first < 100  # mm: the four-bar's trajectories are 26-124 mm long
    assert history[1]["samples_per_s"] > 0 and history[1]["val_invalid"] < 64
