"""planners-bfs: a breadth-first-search backend for ``planners`` (the example plugin)."""

from .backend import BFSBackend

__all__ = ["BFSBackend"]
