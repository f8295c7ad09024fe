"""atomic_write: the new file appears whole, or the old one stays; no temporary file is left."""

import numpy as np
import pytest

from curiousq.files import atomic_write


def test_writes_binary_and_text(tmp_path):
    with atomic_write(tmp_path / "a.npz") as f:
        np.savez(f, x=np.arange(3))
    with np.load(tmp_path / "a.npz", allow_pickle=False) as data:
        assert data["x"].tolist() == [0, 1, 2]
    with atomic_write(tmp_path / "b.txt", "w") as f:
        f.write("é\n")
    assert (tmp_path / "b.txt").read_bytes() == "é\n".encode()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "b.txt"]


def test_an_error_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "table.json"
    path.write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_write(path, "w") as f:
        f.write("half of the new")
        raise KeyboardInterrupt
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["table.json"]


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="mode"), atomic_write(tmp_path / "x", "a"):
        pass
    with pytest.raises(ValueError, match="directory"), atomic_write(tmp_path):
        pass
    with pytest.raises(ValueError, match="does not exist"), atomic_write(tmp_path / "no" / "x"):
        pass


def test_docstring_example_runs():
    import doctest

    import curiousq.files

    assert doctest.testmod(curiousq.files).failed == 0
