"""The symbolic-search backend ``symbolic``: cost-optimal plans by BDD search."""

from .backend import SymbolicBackend

__all__ = ["SymbolicBackend"]
