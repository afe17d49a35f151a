"""The cyclic garbage collector paused while a large ground task is built.

Grounding builds hundreds of thousands of small acyclic objects (tuples, frozensets, frozen
dataclasses, formulas); CPython's cyclic collector scans the young ones again and again while
they are made, which cost more than the building itself on large tasks (blocksworld-new p27 of
the FOND suite: 19 s of CPU to load, 11.5 s with the collector paused). Reference counting
still frees every acyclic object; the collector runs again after the block, once.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator


@contextmanager
def paused_collection() -> Iterator[None]:
    """Disable the cyclic collector in the block; restore its previous state after it (nests)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
