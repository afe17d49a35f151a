"""The reference semantics: the independent, explicit-state judge of every backend.

Written for clarity, not speed, following docs/architecture.md readings 4 (the game), 5 (the
classical reading) and 6 (plans). ``state`` holds states and the next-value solver, ``game``
the two-player step, ``classical`` the determinised planning problem and its searches,
``validate`` the plan and run validators.
"""

from .classical import (DETERMINISATIONS, ClassicalAction, breadth_first_plan, cheapest_plan,
                        classical_action, classical_actions, classical_applicable,
                        classical_successor, has_costs, plan_cost, reachable_states)
from .game import (assumption_violations, enabled, enabled_actions, fair_groups, game_reachable_states,
                   goal_holds, guarantee_violations, joint_choices, successors)
from .state import (SemanticsError, State, check_state, classical_initial_state, initial_states,
                    make_state, state_formula)
from .validate import Validation, explain_false, validate_game_run, validate_plan

__all__ = [
    "DETERMINISATIONS", "ClassicalAction", "SemanticsError", "State", "Validation",
    "assumption_violations", "breadth_first_plan", "cheapest_plan", "check_state",
    "classical_action", "classical_actions", "classical_applicable", "classical_initial_state",
    "classical_successor", "enabled", "enabled_actions", "explain_false", "fair_groups", "game_reachable_states",
    "goal_holds", "guarantee_violations", "has_costs", "initial_states", "joint_choices", "make_state",
    "plan_cost", "reachable_states", "state_formula", "successors", "validate_game_run",
    "validate_plan",
]
