"""Slugs interoperability: ``.structuredslugs`` writer and reader, ``.slugsin`` reader, all to/from ``GR1Spec``.

The names load with their module on first use (PEP 562), so reading a ``.slugsin`` file imports
neither the ``.structuredslugs`` reader nor the writer.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_HOME = {"SLUGSIN": "detect", "STRUCTURED": "detect", "detect_format": "detect",
         "read_slugs_file": "detect", "read_slugs_text": "detect",
         "read_slugsin": "slugsin_reader", "read_slugsin_text": "slugsin_reader",
         "read_structuredslugs": "structured_reader", "read_structuredslugs_text": "structured_reader",
         "slugs_names": "structured_writer", "to_structuredslugs": "structured_writer"}

__all__ = list(_HOME)


def __getattr__(name: str) -> Any:
    """A public name of the package, from its module (imported now if it was not)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names (``__all__``) beside the module's own."""
    return sorted(set(globals()) | set(__all__))
