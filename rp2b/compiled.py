"""How this project compiles its kernels: :func:`njit` is numba's ``njit`` with the project's defaults.

- ``cache=True``: compiled code is kept on disk beside the module (``__pycache__``), so a job
  process loads its kernels instead of compiling them.
- ``error_model="numpy"``: a float division by zero gives inf or NaN, as NumPy's arithmetic does,
  instead of numba's default ("python"), which tests every divisor for zero so that it can raise
  Python's ``ZeroDivisionError``. That test is a branch in every division; it keeps loops with a
  division or a modulo off vector instructions and costs the scalar code a compare and a jump. IEEE
  division rounds the same either way, so every finite result is the same bit for bit (the
  reference vectors, tests/test_compiled.py and the lockstep of docs/speed.md, "NumPy's error
  model"). Where a divisor can be zero the kernel says what it does (the spline's knots are
  distinct, the network's divisors are at least Adam's eps).

A keyword given to :func:`njit` overrides the default (``inline="always"`` and the like pass
through). numba's on-disk cache is keyed by a function's bytecode and its module's file stamp, not by
these options: after a change to :data:`DEFAULTS`, delete the ``__pycache__`` folders' ``*.nbi`` /
``*.nbc`` files (or touch the kernels' modules) so that no kernel is loaded as it was compiled before.
"""
from __future__ import annotations

import numba

__all__ = ["njit", "DEFAULTS"]

#: the options every kernel of the project is compiled with, unless it names its own
DEFAULTS = {"cache": True, "error_model": "numpy"}


def njit(*args, **options):
    """``numba.njit`` with :data:`DEFAULTS`; used as ``@njit`` or ``@njit(option=...)``."""
    return numba.njit(*args, **{**DEFAULTS, **options})
