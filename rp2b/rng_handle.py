"""A NumPy ``Generator`` handed to compiled code as six addresses instead of as the object.

Passing a ``np.random.Generator`` to a numba function costs about 10 µs a call on this machine:
the dispatcher types it in Python (no fast path for it), and the unboxing looks up the bit
generator's ``ctypes`` interface and casts its three function pointers with ``ctypes.cast`` on
every call. The MODE core draws its random numbers in two compiled calls per generation, so for
QSMODE and DQSMODE that is 4-5 % of a run, for MODE about 10 %.

:func:`rng_handle` reads those addresses once, into a small integer array (unboxed like any
array, in well under a microsecond), and :func:`generator_of`, inside compiled code, makes
numba's ``Generator`` value from them. Every draw then goes through the same bit generator
state and the same functions as with the object itself, so the numbers, and the state the
``Generator`` is left in, are the same (tests/test_rng_handle.py).

The value made this way has no Python parent (it cannot be returned to Python) and no
reference to the ``Generator``: the caller keeps the ``Generator`` alive while the handle is
used (the planners hold both for the run). The layout is numba's own model of the type
(``numba.np.random.generator_core``) in the pinned numba version.
"""
from __future__ import annotations

import ctypes

import numba
import numpy as np
from numba.core import cgutils, types
from numba.core.extending import intrinsic
from numba.np.random.generator_core import next_uint32

from .compiled import njit

__all__ = ["rng_handle", "generator_of", "HANDLE_FIELDS", "choice_without_replacement"]

#: The handle's entries, in order: the members of numba's bit generator model.
HANDLE_FIELDS = ("state_address", "state", "next_uint64", "next_uint32", "next_double", "bit_generator")

_GENERATOR = types.NumPyRandomGeneratorType("generator")
_BIT_GENERATOR = types.NumPyRandomBitGeneratorType("bit_generator")


def rng_handle(rng: np.random.Generator) -> np.ndarray:
    """The addresses of ``rng``'s bit generator (:data:`HANDLE_FIELDS`), as a uint64 array."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng_handle needs a numpy.random.Generator, got {type(rng).__name__}")
    c = rng.bit_generator.ctypes

    def address(fn) -> int:
        return int(ctypes.cast(fn, ctypes.c_void_p).value)
    return np.array([int(c.state_address), int(c.state.value), address(c.next_uint64), address(c.next_uint32),
                     address(c.next_double), int(c.bit_generator.value)], dtype=np.uint64)


@intrinsic
def generator_of(typingctx, handle):
    """numba's ``Generator`` value of the addresses ``handle`` (:func:`rng_handle`), in compiled code."""
    if not (isinstance(handle, types.Array) and handle.dtype == types.uint64 and handle.ndim == 1):
        return None
    sig = _GENERATOR(handle)

    def codegen(context, builder, signature, args):
        arr = context.make_array(signature.args[0])(context, builder, args[0])

        def field(i):           # uint64 entries: numba's uintp on the 64-bit platforms it supports
            return builder.load(cgutils.gep_inbounds(builder, arr.data, i))
        bitgen = cgutils.create_struct_proxy(_BIT_GENERATOR)(context, builder)
        bitgen.parent = cgutils.get_null_value(bitgen.parent.type)
        for i, name in enumerate(HANDLE_FIELDS):
            setattr(bitgen, name if name in ("state_address", "state", "bit_generator") else f"fnptr_{name}",
                    field(i))
        gen = cgutils.create_struct_proxy(_GENERATOR)(context, builder)
        gen.bit_generator = bitgen._getvalue()
        gen.meminfo = cgutils.get_null_value(gen.meminfo.type)   # no reference held: the caller keeps rng
        gen.parent = cgutils.get_null_value(gen.parent.type)
        return gen._getvalue()
    return sig, codegen


@njit
def _bounded(bitgen, high):  # pragma: no cover - compiled
    """Uniform in [0, high] for 0 <= high < 2**32, as NumPy's ``random_bounded_uint64`` draws it for
    ``choice`` and ``shuffle`` (Lemire's multiply-and-reject on 32-bit draws)."""
    if high == 0:
        return np.int64(0)
    if high == 0xFFFFFFFF:
        return np.int64(next_uint32(bitgen))
    excl = np.uint64(high) + np.uint64(1)
    m = np.uint64(next_uint32(bitgen)) * excl
    low = m & np.uint64(0xFFFFFFFF)
    if low < excl:
        threshold = (np.uint64(0xFFFFFFFF) - np.uint64(high)) % excl
        while low < threshold:
            m = np.uint64(next_uint32(bitgen)) * excl
            low = m & np.uint64(0xFFFFFFFF)
    return np.int64(m >> np.uint64(32))


@njit
def choice_without_replacement(rng, pop, size):  # pragma: no cover - compiled
    """``rng.choice(pop, size=size, replace=False)`` of a NumPy Generator, in compiled code: the
    same draws in the same order, so the same indices and the same state after (NumPy's two
    paths: a partial shuffle of ``arange(pop)`` for a large ``pop`` and a large share, otherwise
    Floyd's algorithm and a shuffle of the picks). ``pop`` below 2**32."""
    bg = rng.bit_generator
    if pop > 10000 and size > pop // 50:
        a = np.arange(pop)
        for i in range(pop - 1, max(pop - size, 1) - 1, -1):
            j = _bounded(bg, i)
            t = a[j]
            a[j] = a[i]
            a[i] = t
        return a[pop - size:].copy()
    idx = np.empty(size, np.int64)
    seen = set()
    seen.add(np.int64(-1))
    for j in range(pop - size, pop):
        v = _bounded(bg, j)
        if v in seen:
            v = np.int64(j)
        seen.add(v)
        idx[j - pop + size] = v
    for i in range(size - 1, 0, -1):
        j = _bounded(bg, i)
        t = idx[j]
        idx[j] = idx[i]
        idx[i] = t
    return idx
