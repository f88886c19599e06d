"""planners/npzfile.py: a model file that np.load reads back unchanged, deflating only what shrinks."""
import io
import zipfile

import numpy as np

from planners.npzfile import save_npz


def _arrays():
    rng = np.random.default_rng(3)
    return {"kind": np.array("cell_qnetwork"), "P0": rng.standard_normal((5000, 32)),
            "M0": np.zeros((5000, 32)), "mask": rng.random((400, 8)) < 0.1,
            "idx": np.arange(10, dtype=np.int32), "scale": np.array(2.5)}


def test_round_trip_keeps_values_and_dtypes():
    a = _arrays()
    buf = io.BytesIO()
    save_npz(buf, a)
    buf.seek(0)
    back = np.load(buf, allow_pickle=False)
    assert sorted(back.files) == sorted(a)
    for k, v in a.items():
        assert back[k].dtype == v.dtype and back[k].shape == v.shape, k
        assert np.array_equal(back[k], v), k


def test_deflates_only_what_shrinks():
    buf = io.BytesIO()
    save_npz(buf, _arrays())
    with zipfile.ZipFile(io.BytesIO(buf.getvalue())) as zf:
        kinds = {i.filename: i.compress_type for i in zf.infolist()}
        sizes = {i.filename: (i.compress_size, i.file_size) for i in zf.infolist()}
    assert kinds["P0.npy"] == zipfile.ZIP_STORED           # random doubles: not worth deflating
    assert kinds["M0.npy"] == zipfile.ZIP_DEFLATED         # zeros: deflated, and far smaller
    assert sizes["M0.npy"][0] < sizes["M0.npy"][1] / 50
    assert kinds["kind.npy"] == zipfile.ZIP_DEFLATED       # small members always deflated


def test_a_path_is_written_as_given(tmp_path):
    save_npz(tmp_path / "model_run0", _arrays())
    assert [p.name for p in tmp_path.iterdir()] == ["model_run0"]     # no ".npz" added
    assert np.array_equal(np.load(tmp_path / "model_run0")["P0"], _arrays()["P0"])


def test_equal_arrays_give_equal_files():
    one, two = io.BytesIO(), io.BytesIO()
    save_npz(one, _arrays())
    save_npz(two, _arrays())
    assert one.getvalue() == two.getvalue()
