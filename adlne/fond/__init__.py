"""Grounded FOND tasks: the input of the gr1 backend's FOND engines (strong and strong-cyclic policies)."""

from .task import CondEffect, Effect, FondTask, Literals, Operator

__all__ = ["CondEffect", "Effect", "FondTask", "Literals", "Operator"]
