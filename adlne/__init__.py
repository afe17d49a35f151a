"""ADLnE: the action language with environment agents and non-deterministic effects."""

from .model import Action, Clause, Condition, Constraint, Model, Outcome, Penalty, Pos, Variable, VarKind

__all__ = ["Action", "Clause", "Condition", "Constraint", "Model", "Outcome", "Penalty", "Pos",
           "Variable", "VarKind"]
