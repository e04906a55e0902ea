"""Numba's on-disk cache of the compiled layer, kept from running code built for other sources.

numba keys the cache of a function on the timestamp of the file that defines it, and nothing
else: it does not notice a change to the column layouts of :mod:`hexapod_env.layout` (whose
offsets it froze into the machine code as constants), to a constant imported from another
module, or to a compiled function of another file that it inlined (``simulate`` in
:mod:`~hexapod_env.compiled.world_loop` carries the controller tick, the body layer and the leg
model in its machine code). :data:`FINGERPRINT` hashes all of that: the layouts, the frozen
outside constants and the source of every module of this package. Each compiled module compiles
it into a cached function of its own file (``_cache_fingerprint``) and, at import, calls
:func:`drop_stale_cache`: a cache built for another fingerprint is dropped, so everything
recompiles once.

:data:`jit` is the one decorator of the layer: ``numba.njit(cache=True, nogil=True)``.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba

from hexapod_env import layout
from hexapod_env.gait import SWING_FREEZE
from hexapod_env.kinematics import AXIS_TOLERANCE, AZIMUTH_DAMPING

__all__ = ["FINGERPRINT", "FROZEN_CONSTANTS", "compiled_functions", "drop_stale_cache", "jit"]

jit = numba.njit(cache=True, nogil=True)

FROZEN_CONSTANTS = {
    "layout.FINGERPRINT": layout.FINGERPRINT,
    "kinematics.AXIS_TOLERANCE": AXIS_TOLERANCE,
    "kinematics.AZIMUTH_DAMPING": AZIMUTH_DAMPING,
    "gait.SWING_FREEZE": SWING_FREEZE,
}
"""The values from outside this package that compiled code reads as globals (numba freezes
them into the machine code)."""


def _fingerprint() -> str:
    h = hashlib.sha256(repr(sorted(FROZEN_CONSTANTS.items())).encode())
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


FINGERPRINT = _fingerprint()
"""sha256 of :data:`FROZEN_CONSTANTS` and of the source of every module of the compiled layer."""


def compiled_functions(namespace: dict) -> list:
    """The numba dispatchers defined in the module whose globals are ``namespace`` (not those
    it imported)."""
    return [
        value
        for value in namespace.values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
        and value.py_func.__module__ == namespace["__name__"]
    ]


def drop_stale_cache(namespace: dict) -> bool:
    """Drop the cached machine code of a compiled module when it was built for another
    :data:`FINGERPRINT`; returns True when it was dropped.

    ``namespace``: the module's globals, with its ``_cache_fingerprint``, a cached compiled
    function returning ``FINGERPRINT``: loaded from the cache, it returns the fingerprint the
    cache was built for. Call it at the end of the module, before any function has compiled.
    """
    compiled_fingerprint = namespace["_cache_fingerprint"]
    if compiled_fingerprint() == FINGERPRINT:
        return False
    for function in compiled_functions(namespace):
        try:
            function._cache.flush()
        except OSError:  # a read-only cache: nothing was loaded from it but the guard
            pass
    compiled_fingerprint.recompile()
    return True
