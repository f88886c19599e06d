"""Saving the arrays of a learned model as one ``.npz`` file, quickly.

``np.savez_compressed`` deflates every array. A network's weights are
random-looking doubles that deflate to 96 % of their size, at about 30 MB/s:
for DQSMODE's cell network (two weight matrices of cells x 32 doubles) that
was 0.3 s per saved model, half of a warm-start pair's cold run on a small
map. :func:`save_npz` writes the same members (``NAME.npy``, read back by
``np.load`` as before, values and dtypes unchanged) and deflates a member only
when a sample of it deflates well; the zero-filled moments and masks still
shrink as before. The member times are fixed, so equal arrays give equal files.
"""
from __future__ import annotations

import zipfile
import zlib
from pathlib import Path
from typing import BinaryIO

import numpy as np

#: elements of an array sampled (evenly spaced) to decide whether to deflate it
SAMPLE = 4096
#: deflate a member when the sample shrinks below this share of its size
DEFLATE_BELOW = 0.8
_DATE = (1980, 1, 1, 0, 0, 0)


def _deflates(a: np.ndarray) -> bool:
    flat = a.reshape(-1)
    if flat.nbytes <= 64 * 1024:       # small: deflating costs nothing worth saving
        return True
    step = max(1, flat.size // SAMPLE)
    sample = np.ascontiguousarray(flat[::step][:SAMPLE]).tobytes()
    return len(zlib.compress(sample, 1)) < DEFLATE_BELOW * len(sample)


def save_npz(file: str | Path | BinaryIO, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` as an ``.npz`` archive (see the module) to ``file``: a path, used as given
    (no ``.npz`` added, unlike ``np.savez``), or an open binary file."""
    with zipfile.ZipFile(file, mode="w", allowZip64=True) as zf:
        for name, value in arrays.items():
            a = np.asanyarray(value)
            info = zipfile.ZipInfo(name + ".npy", date_time=_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED if _deflates(a) else zipfile.ZIP_STORED
            with zf.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, a, allow_pickle=False)
