"""Backends are found through the entry-point group ``planners.backends``.

An entry point names a class (or a zero-argument factory) whose instances satisfy
``planners.base.Backend``. Our own backends are registered the same way in ``pyproject.toml``,
so an installed third-party package adds one with no change here. ``get`` of one of our own
names (``BUILTIN``, the same table as ``pyproject.toml``'s, which a test keeps equal) imports it
without reading every installed distribution's entry points: ``importlib.metadata`` and that scan
cost a ``planners solve`` about 50 ms of its start-up. So a plugin cannot shadow a built-in name
(``registered`` says so in the log); it adds new names.
"""

from __future__ import annotations

import importlib
import logging
from dataclasses import dataclass
from typing import Any

from adlne.errors import PlannersError

from .base import Backend

GROUP = "planners.backends"
DISTRIBUTION = "planners"
BUILTIN = {"gr1": "planners.backends.gr1:GR1Backend", "sat": "planners.backends.sat:SATBackend",
           "goap": "planners.backends.goap:GOAPBackend", "symbolic": "planners.backends.symbolic:SymbolicBackend"}
"""Our own backends, name -> ``MODULE:FACTORY``, as in ``pyproject.toml`` (``tests/test_startup.py``)."""
log = logging.getLogger(__name__)


def entry_points(group: str) -> Any:
    """The installed entry points of ``group`` (``importlib.metadata`` is imported only here)."""
    from importlib.metadata import entry_points as found

    return found(group=group)


@dataclass(frozen=True)
class Registered:
    """A backend entry point: its name, where it comes from, and how to make it."""

    name: str
    value: str
    distribution: str

    def load(self) -> Backend:
        """Import and instantiate the backend."""
        if self.distribution == DISTRIBUTION and BUILTIN.get(self.name) == self.value:
            factory = _target(self.value)
        else:
            ep = next(e for e in entry_points(group=GROUP) if e.name == self.name and e.value == self.value)
            factory = ep.load()
        backend = factory()
        if not isinstance(backend, Backend):
            raise PlannersError(f"entry point {self.name} = {self.value} is not a planners backend")
        return backend


def _target(value: str) -> Any:
    """The object ``MODULE:ATTR`` names (an entry point's value)."""
    module_name, _, attr = value.partition(":")
    return getattr(importlib.import_module(module_name), attr)


def registered() -> dict[str, Registered]:
    """Every backend, by name: ours (``BUILTIN``) first, then the entry points (the first one wins on a duplicate name)."""
    out = {name: Registered(name, value, DISTRIBUTION) for name, value in BUILTIN.items()}
    for ep in entry_points(group=GROUP):
        dist = ep.dist.name if ep.dist is not None else "?"
        if ep.name in BUILTIN and ep.value == BUILTIN[ep.name] and dist == DISTRIBUTION:
            continue
        if ep.name in out:
            log.warning("backend %s from %s shadowed by %s", ep.name, dist, out[ep.name].distribution)
            continue
        out[ep.name] = Registered(ep.name, ep.value, dist)
    return dict(sorted(out.items()))


def load_factory(target: str) -> Backend:
    """The backend that ``MODULE:FACTORY`` makes (a plugin not installed yet); clear errors otherwise.

    This is the one loader of such names: ``planners compare --backends NAME=MODULE:FACTORY`` and
    the equivalence suite's ``--backend MODULE:FACTORY`` both use it.
    """
    module_name, sep, attr = target.partition(":")
    if not sep or not module_name or not attr:
        raise PlannersError(f"{target!r}: expected MODULE:FACTORY, e.g. planners_bfs:BFSBackend")
    try:
        factory = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise PlannersError(f"cannot import backend {target!r}: {exc}") from None
    backend = factory()
    if not isinstance(backend, Backend):
        raise PlannersError(f"{target} is not a planners backend (see docs/plugins.md)")
    return backend


def get(name: str) -> Backend:
    """The backend called ``name``; a clear error when none is installed under that name."""
    if name in BUILTIN:
        return Registered(name, BUILTIN[name], DISTRIBUTION).load()
    found = registered()
    if name not in found:
        known = ", ".join(found) or "none"
        raise PlannersError(f"no backend named {name!r} (installed: {known})")
    return found[name].load()
