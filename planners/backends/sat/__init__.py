"""The bounded SAT/SMT planner backend ``sat`` (Kautz & Selman 1996; Rintanen et al. 2006)."""

from .backend import SATBackend

__all__ = ["SATBackend"]
