"""numba's on-disk cache, loaded without the full target refresh that a compilation needs.

``numba.core.caching.FunctionCache.load_overload`` refreshes the CPU target context before it
looks in the cache: it imports and installs every implementation registry numba has (numpy,
``typed``, random, linalg, ...: about 0.3-0.5 CPU s in a fresh process, most of the first
call of a cached kernel). Code that was compiled already needs none of that to run: only the
runtime (NRT, for the arrays a kernel allocates) must be initialised. ``LeanCache`` does that
and reads the cache; on a miss it refreshes as numba does, so a compilation is unchanged (the
compiler refreshes the contexts itself too). ``lean`` installs it on a dispatcher made with
``cache=True``; with a numba whose internals differ it leaves the dispatcher as it was.
"""

from __future__ import annotations

import logging

log = logging.getLogger(__name__)

try:
    from numba.core.caching import FunctionCache
    from numba.core.runtime import rtsys
except ImportError:     # pragma: no cover - a numba without these internals: numba's own cache
    FunctionCache = None


if FunctionCache is not None:
    class LeanCache(FunctionCache):
        """A ``FunctionCache`` whose load initialises only the runtime, not every registry."""

        def load_overload(self, sig, target_context):
            """The cached compile result of ``sig`` (or None), read without the target refresh."""
            rtsys.initialize(target_context)
            with self._guard_against_spurious_io_errors():
                found = self._load_overload(sig, target_context)
                if found is not None:
                    return found
            return super().load_overload(sig, target_context)


def lean(dispatcher):
    """``dispatcher`` (an ``njit(cache=True)`` function) with its cache read as ``LeanCache``."""
    cache = getattr(dispatcher, "_cache", None)
    if FunctionCache is None or type(cache) is not FunctionCache:
        log.debug("numba cache of %s left as numba made it", getattr(dispatcher, "__name__", dispatcher))
        return dispatcher
    dispatcher._cache = LeanCache(dispatcher.py_func)
    return dispatcher
