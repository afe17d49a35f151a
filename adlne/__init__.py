"""ADLnE: the action language with environment agents and non-deterministic effects.

The model's classes are given from ``adlne.model`` on first use (PEP 562), so that a reader of
another format (a ``.slugsin`` file) imports none of them.
"""

from __future__ import annotations

from typing import Any

__all__ = ["Action", "Clause", "Condition", "Constraint", "Model", "Outcome", "Penalty", "Pos",
           "Variable", "VarKind"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import model

        return getattr(model, name)
    raise AttributeError(f"module 'adlne' has no attribute {name!r}")
