"""Grounding of the classical reading (spec section 7) into a STRIPS-like task; shared by SAT and A*."""

from .task import GroundOperator, GroundTask

__all__ = ["GroundOperator", "GroundTask"]
