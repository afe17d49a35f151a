"""The grounded A* (GOAP) backend ``goap``."""

from .backend import GOAPBackend

__all__ = ["GOAPBackend"]
