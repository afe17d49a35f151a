"""FOND policies: a file that maps states (their true atoms) to actions, stepped with the runtime's API.

The format (docs/controllers.md), for a planner of fully observable non-deterministic problems
(a FOND PDDL problem read by ``planners``, or any ADLnE model) to write::

    {"format": "planners-policy", "version": 1,
     "problem": {"file": "...", "domain": "...", "defines": {}, "sha256": "...", "source": "..."},
     "rules": [
       {"state": ["at_a", "holding_b"], "action": "put_b_a"},
       {"state": ["at_a"], "values": {"fuel": 3}, "action": "refuel"},
       {"state": ["at_b", "done"], "action": null}]}

A rule's ``state`` lists the Boolean variables that are true (every other Boolean variable is
false); ``values`` gives every integer variable (none in a PDDL problem). ``action`` is the
grounded name of a ``SYS`` action (``null``: idle), or ``actions`` maps several ``SYS`` tags to
theirs. The policy is positional: the action depends on the state only. A state no rule lists is
answered by idling when the first ``Goal`` holds there, and is an error otherwise. Each input is
checked against the model's assumptions like a strategy's (``problem`` embeds the model).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from adlne.expr import holds
from adlne.model import Model

from . import core
from .controller import StateController
from .fileformat import file_error as _error
from .fileformat import load_problem_model, read_document

POLICY_FORMAT = "planners-policy"


def read_policy(path: str | Path, model: Model | None = None,
                document: tuple[dict[str, Any], str] | None = None) -> tuple[Model, dict[tuple, dict[str, str | None]]]:
    """The model and the rules (full state in declaration order -> actions per SYS tag) of a policy file.

    ``document`` is the file already read (``fileformat.read_document``), if it was.
    """
    p = str(path)
    doc, text = document or read_document(p, (POLICY_FORMAT,))
    model = model or load_problem_model(doc, p)
    rules = doc.get("rules")
    if not isinstance(rules, list):
        raise _error(p, text, ["rules"], "missing", "a list of {'state': [ATOMS], 'action': NAME} objects")
    bools = {v.name for v in model.variables if v.is_bool}
    ints = [v for v in model.variables if not v.is_bool]
    table: dict[tuple, dict[str, str | None]] = {}
    for i, rule in enumerate(rules):
        where: list[str | int] = ["rules", i]
        if not isinstance(rule, dict) or not isinstance(rule.get("state"), list):
            raise _error(p, text, where, "not a rule", "{'state': [ATOMS], 'action': NAME or null}")
        true = rule["state"]
        unknown = [a for a in true if a not in bools]
        if unknown:
            raise _error(p, text, where + ["state"], f"{unknown[0]!r} is not a Boolean variable of {model.file}")
        values = rule.get("values") or {}
        missing = [v.name for v in ints if v.name not in values]
        if missing or not isinstance(values, dict):
            raise _error(p, text, where, f"no value for the integer variable {missing[0] if missing else '?'}",
                         "'values': {NAME: INT} for every integer variable")
        key = []
        for v in model.variables:
            x = (1 if v.name in true else 0) if v.is_bool else values[v.name]
            if not isinstance(x, int) or not v.lo <= x <= v.hi:
                raise _error(p, text, where, f"{v.name} = {x!r} is outside its domain", f"{v.lo}..{v.hi}")
            key.append(x)
        actions = _rule_actions(rule, model, p, text, where)
        if tuple(key) in table and table[tuple(key)] != actions:
            raise _error(p, text, where, "a second rule for the same state with other actions",
                         "one rule per state (a policy is a function)")
        table[tuple(key)] = actions
    return model, table


def _rule_actions(rule: Mapping[str, Any], model: Model, p: str, text: str,
                  where: list[str | int]) -> dict[str, str | None]:
    if "actions" in rule:
        chosen = rule["actions"]
        if not isinstance(chosen, dict):
            raise _error(p, text, where, "'actions' is not an object", "{SYS_TAG: ACTION or null}")
    elif len(model.sys_tags) <= 1:
        chosen = {model.sys_tags[0]: rule.get("action")} if model.sys_tags else {}
    else:
        raise _error(p, text, where, f"{model.file} has {len(model.sys_tags)} SYS tags", "'actions': {TAG: ACTION}")
    out: dict[str, str | None] = {t: None for t in model.sys_tags}
    for tag, name in chosen.items():
        if tag not in out:
            raise _error(p, text, where, f"{tag!r} is not a SYS tag with actions of {model.file}")
        if name is not None:
            act = model.action.get(name)
            if act is None or act.tag != tag:
                raise _error(p, text, where, f"{name!r} is not an action of {tag}")
        out[tag] = name
    return out


class PolicyController(StateController):
    """A positional policy (state -> actions) with the runtime's API."""

    kind = "policy"

    def __init__(self, model: Model, table: Mapping[tuple, Mapping[str, str | None]], recovery: str = "stop"):
        self.table = dict(table)
        super().__init__(model, recovery)

    @classmethod
    def from_file(cls, path: str | Path, model: Model | None = None, recovery: str = "stop",
                  document: tuple[dict[str, Any], str] | None = None) -> "PolicyController":
        """Load a policy file (see the module docstring)."""
        m, table = read_policy(path, model, document)
        return cls(m, table, recovery)

    def step(self, inputs: Mapping[str, Any]) -> core.Step:
        """The policy's actions for the current state."""
        x, note = self._read(inputs, "continued")
        actions = self.table.get(tuple(x[n] for n in self.variables))
        if actions is None:
            if self.model.goals and holds(self.model.goals[0].formula, x):
                actions = {t: None for t in self.tags}
            else:
                true = [n for n in self.variables if self.model.var[n].is_bool and x[n]]
                raise self.Error(f"the policy has no rule for the state {x} (true atoms: {', '.join(true) or 'none'})")
        return self._take(x, actions, None, note)


def policy_text(model: Model, problem: Mapping[str, Any], rules: list[tuple[Mapping[str, int], Mapping[str, str | None]]]) -> str:
    """A policy file's JSON text (for planners that produce policies, and for tests)."""
    import json

    rows = []
    for state, actions in rules:
        row: dict[str, Any] = {"state": [v.name for v in model.variables if v.is_bool and state[v.name]]}
        ints = {v.name: int(state[v.name]) for v in model.variables if not v.is_bool}
        if ints:
            row["values"] = ints
        if len(model.sys_tags) == 1:
            row["action"] = actions.get(model.sys_tags[0])
        else:
            row["actions"] = dict(actions)
        rows.append(json.dumps(row))
    head = {"format": POLICY_FORMAT, "version": 1, "problem": dict(problem)}
    body = ",\n".join(rows)
    return "{\n" + ",\n".join(f"{json.dumps(k)}: {json.dumps(v)}" for k, v in head.items()) + \
        ',\n"rules": [\n' + body + "\n]}\n"
