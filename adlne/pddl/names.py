"""ADLnE names for PDDL atoms and actions: ``pred_arg1_arg2`` (lower case, ``-`` and ``.`` as ``_``).

The names are plain identifiers, so a converted model can be written as an ``.adl`` file and read
back with the same names. A name that is an ADLnE keyword gets a trailing ``_``; a name that two
different atoms (or actions) would share gets ``_2``, ``_3``, ... in order of appearance.
"""

from __future__ import annotations

import re

RESERVED = frozenset({
    "domain", "const", "var", "input", "bool", "init", "goal", "action", "precond", "effect",
    "cost", "fairness", "guarantee", "assume", "penalty", "agent", "true", "false", "forall",
    "exists", "in", "effects",
})
_BAD = re.compile(r"[^A-Za-z0-9_]")


def identifier(text: str) -> str:
    """``text`` as an ADLnE identifier: lower case, other characters as ``_``, keywords escaped."""
    name = _BAD.sub("_", text.lower())
    if not name or name[0].isdigit():
        name = "_" + name
    if name in RESERVED:
        name += "_"
    return name


def ground_name(head: str, args: tuple[str, ...]) -> str:
    """The name of ``(head a1 ... an)``: ``head_a1_..._an``."""
    return identifier("_".join((head,) + tuple(args)))


class Namer:
    """Hands out unique names, disambiguating clashes with a numeric suffix."""

    def __init__(self, taken: set[str] | None = None):
        self.taken: set[str] = set(taken or ())

    def unique(self, name: str) -> str:
        """``name``, or ``name_k`` for the smallest ``k >= 2`` not yet taken."""
        out, k = name, 2
        while out in self.taken:
            out, k = f"{name}_{k}", k + 1
        self.taken.add(out)
        return out
