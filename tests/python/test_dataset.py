# Dataset folders from Python: the command line's files mapped, several
# folders as one, and every fault `train` refuses refused here too.
import json
import shutil
import subprocess

import numpy as np
import pytest

import mechsynth
from conftest import BIN, EXAMPLES


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("data")
    made = []
    for shard in ("0/2", "1/2"):  # two shards of one job: disjoint sets, as the reader requires
        out = root / f"shard{shard[0]}"
        subprocess.run([BIN, "dataset", str(EXAMPLES / "fourbar_paper.linkage"), "--random", "600", "--seed", "1",
                        "--shard", shard, "--out", str(out), "--no-progress"], check=True, capture_output=True)
        made.append(out)
    return made


def test_one_folder_is_its_files_mapped(folders):
    data = mechsynth.open_dataset(folders[0])
    meta = json.loads((folders[0] / "meta.json").read_text())
    assert len(data) == meta["counts"]["valid"] and 100 < len(data) < 300
    assert isinstance(data.params, np.memmap) and isinstance(data.trajectories, np.memmap)
    assert data.trajectories.shape == (len(data), 500, 2) and data.trajectories.dtype == np.float32
    assert data.parameter_names == ["xA", "yA", "xB", "yB", "xO2", "yO2"] and data.outputs == ["E"]
    # a set's trajectory is its simulation at the dataset's tolerance, to float32
    model = mechsynth.Model.load(str(EXAMPLES / "fourbar_paper.linkage"))
    for i in (0, len(data) - 1):
        run = model.simulate(data.params[i], rtol=3e-7)
        assert np.array_equal(run.points[:, 0, :].astype(np.float32), data.trajectories[i])


def test_two_folders_read_as_one(folders):
    a, b = mechsynth.open_dataset(folders[0]), mechsynth.open_dataset(folders[1])
    both = mechsynth.open_dataset(*folders)
    assert len(both) == len(a) + len(b)
    rows = np.array([len(a) + 3, 0, len(a) - 1, len(both) - 1])
    P, X = both.batch(rows)
    assert np.array_equal(P[0], b.params[3]) and np.array_equal(X[2], a.trajectories[len(a) - 1])
    assert np.array_equal(P[3], b.params[len(b) - 1])
    assert set(both.index) == set(a.index) | set(b.index) and len(set(both.index)) == len(both)
    with pytest.raises(IndexError):
        both.batch([len(both)])


def test_a_flipped_byte_is_found_as_train_finds_it(folders, tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(folders[0], broken)
    data = bytearray((broken / "trajectories.npy").read_bytes())
    data[len(data) // 2] ^= 0x10
    (broken / "trajectories.npy").write_bytes(bytes(data))
    with pytest.raises(ValueError, match="trajectories.npy") as e:
        mechsynth.open_dataset(broken)
    train = subprocess.run([BIN, "train", str(broken), "--epochs", "1", "--out", str(tmp_path / "n.msnet")],
                           capture_output=True, text=True)
    assert train.returncode == 2 and str(e.value) in train.stderr
    mechsynth.open_dataset(broken, check="header")  # the header alone is intact


def test_missing_and_foreign_folders(folders, tmp_path):
    with pytest.raises(FileNotFoundError, match="no dataset folder"):
        mechsynth.open_dataset(tmp_path / "none")
    with pytest.raises(ValueError):
        mechsynth.open_dataset(tmp_path)  # a folder that holds no dataset
    with pytest.raises(ValueError, match="is given twice"):
        mechsynth.open_dataset(folders[0], folders[0])
    with pytest.raises(ValueError, match="at least one folder"):
        mechsynth.open_dataset()
