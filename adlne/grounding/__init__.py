"""Grounding of the classical reading (spec section 7) into a STRIPS-like task; shared by SAT and A*."""

from .fdr import FDTask, finite_domain
from .ground import ground, int_atom, sys_actions
from .invariants import exactly_one, is_mutex_group, mutex_groups
from .relaxed import Levels, goal_relaxed_reachable, relaxed_levels, relaxed_reachable
from .show import format_operator, format_task
from .state import GOAL_ATOM, applicable, apply, atoms_to_state, goal_reached, state_to_atoms
from .task import GroundOperator, GroundTask

__all__ = ["FDTask", "GOAL_ATOM", "GroundOperator", "GroundTask", "exactly_one", "finite_domain",
           "is_mutex_group", "mutex_groups", "Levels", "applicable", "apply",
           "atoms_to_state", "format_operator", "format_task", "goal_reached", "goal_relaxed_reachable",
           "ground", "int_atom", "relaxed_levels", "relaxed_reachable", "state_to_atoms", "sys_actions"]
