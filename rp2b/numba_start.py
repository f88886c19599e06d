"""Start-up of a short process that only loads cached kernels (``python -m rp2b evaluate``).

The first compiled function a process calls, even one loaded from numba's
on-disk cache, makes numba import all of its implementation modules. One of
them, ``numba.np.arraymath``, probes for BLAS at import time by importing
``scipy.linalg.cython_blas``; on this machine that import costs 0.2 s of
CPU (``scipy.linalg`` imports scipy's array-API layer, which walks every
attribute of numpy and so imports ``numpy.f2py``), a quarter of the whole
start-up of ``evaluate``.

The probe's answer (``_HAVE_BLAS``) only chooses how numba compiles
``np.correlate`` and ``np.convolve``, which no kernel of :mod:`rp2b.kernels`
uses; ``np.dot`` and ``np.linalg`` ask for scipy again when they are typed.
:func:`skip_blas_probe` refuses scipy to that one probe (and to nothing
else: the refusal applies only while ``numba.np.arraymath`` is being
imported), so the kernels load as before, bit for bit the same machine code,
without the 0.2 s. It is meant for processes that run our kernels only; the
planners' processes do not use it.
"""
from __future__ import annotations

import sys
from contextlib import contextmanager

__all__ = ["skip_blas_probe"]

_PROBING_MODULE = "numba.np.arraymath"
_PROBE_RESULT = "_HAVE_BLAS"


class _RefuseScipyToTheBlasProbe:
    """A meta-path finder that refuses ``scipy`` while numba's BLAS probe runs."""

    def find_spec(self, name, path=None, target=None):
        if name == "scipy" or name.startswith("scipy."):
            mod = sys.modules.get(_PROBING_MODULE)
            if mod is not None and not hasattr(mod, _PROBE_RESULT):
                raise ImportError(f"{name} is not imported for numba's BLAS probe (rp2b.numba_start)")
        return None


@contextmanager
def skip_blas_probe():
    """Within the block, numba's import-time BLAS probe finds no scipy.

    Does nothing when the probe has already run or scipy is already imported
    (then the probe is cheap).
    """
    if _PROBING_MODULE in sys.modules or "scipy.linalg" in sys.modules:
        yield
        return
    finder = _RefuseScipyToTheBlasProbe()
    sys.meta_path.insert(0, finder)
    try:
        yield
    finally:
        try:
            sys.meta_path.remove(finder)
        except ValueError:
            pass
