"""FOND policies: a file that maps states (full or partial) to actions, stepped with the runtime's API.

The format (docs/controllers.md), for a planner of fully observable non-deterministic problems
(a FOND PDDL problem read by ``planners``, or any ADLnE model) to write::

    {"format": "planners-policy", "version": 1,
     "problem": {"file": "...", "domain": "...", "defines": {}, "sha256": "...", "source": "..."},
     "rules": [
       {"holds": ["at_a"], "not": ["holding_b"], "action": "put_b_a"},
       {"state": ["at_a", "holding_b"], "action": "put_b_a"},
       {"state": ["at_a"], "values": {"fuel": 3}, "action": "refuel"}]}

A rule names a partial state: ``holds`` lists Boolean variables that are true, ``not`` those
that are false, ``values`` (optional) the values of some integer variables; every variable it
does not name may have any value. A ``state`` rule (the full-state form) names every variable:
``state`` lists the true Boolean variables (every other one is false) and ``values`` gives every
integer variable. ``action`` is the grounded name of a ``SYS`` action (``null``: idle), or
``actions`` maps several ``SYS`` tags to theirs.

The matching rule (``PolicyTable.winners``): a state *matches* a rule when it agrees with it on
every variable the rule names; among the rules a state matches, those that name the most
variables win. The policy is defined in a state when its winners have the same actions (two
winners with different actions: the state is *ambiguous*, an error), and a state no rule
matches is answered by idling when the first ``Goal`` holds there, and is an error otherwise.
The policy is positional: the action depends on the state only. Two rules that name the same
values with different actions are refused when the file is read.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from adlne.expr import holds
from adlne.model import Model

from . import core
from .controller import StateController
from .fileformat import file_error as _error
from .fileformat import load_problem_model, read_document

POLICY_FORMAT = "planners-policy"


@dataclass(frozen=True)
class PolicyRule:
    """One rule: the variables it names with their values (a partial state), and the actions taken there."""

    named: tuple[tuple[str, int], ...]          # (variable, value) in declaration order
    actions: tuple[tuple[str, str | None], ...]  # (SYS tag, action or None)
    where: str = ""                              # where the file has it (for messages)

    @property
    def names(self) -> frozenset[str]:
        """The variables the rule names."""
        return frozenset(n for n, _ in self.named)

    def action_map(self) -> dict[str, str | None]:
        """The actions per SYS tag."""
        return dict(self.actions)


class AmbiguousRules(Exception):
    """Several winning rules with different actions match a state (internal: callers say so their way)."""


class PolicyTable:
    """The rules of a policy, indexed for matching (see the module docstring for the matching rule)."""

    def __init__(self, variables: Sequence[str], rules: Iterable[PolicyRule]):
        self.variables = tuple(variables)
        self.rules: tuple[PolicyRule, ...] = tuple(rules)
        groups: dict[tuple[str, ...], dict[tuple[int, ...], list[int]]] = {}
        first, second = itemgetter(0), itemgetter(1)
        for i, r in enumerate(self.rules):
            groups.setdefault(tuple(map(first, r.named)), {}).setdefault(tuple(map(second, r.named)), []).append(i)
        self._groups = groups
        self._patterns = sorted(((frozenset(p), p) for p in groups), key=lambda fp: -len(fp[1]))
        self.full = all(len(p) == len(self.variables) for p in groups)

    def __len__(self) -> int:
        return len(self.rules)

    def winners(self, state: Mapping[str, int], within: frozenset[str] | None = None) -> list[int]:
        """The indices of the matching rules that name the most variables (``within``: only rules naming no other)."""
        best: list[int] = []
        size = -1
        for names, pattern in self._patterns:
            if len(pattern) < size:
                break
            if within is not None and (len(pattern) > len(within) or not names <= within):
                continue
            hit = self._groups[pattern].get(tuple(map(state.__getitem__, pattern)))
            if hit:
                best.extend(hit)
                size = len(pattern)
        return best

    def actions_at(self, state: Mapping[str, int], within: frozenset[str] | None = None) -> dict[str, str | None] | None:
        """The policy's actions in ``state`` (None: no rule matches); ``AmbiguousRules`` when winners disagree."""
        found = self.winners(state, within)
        if not found:
            return None
        acts = {self.rules[i].actions for i in found}
        if len(acts) > 1:
            raise AmbiguousRules(" and ".join(self.rules[i].where or f"rule {i + 1}" for i in found))
        return self.rules[found[0]].action_map()

    @classmethod
    def of_states(cls, model: Model, table: Mapping[tuple, Mapping[str, str | None]]) -> "PolicyTable":
        """The table of full states (declaration order) -> actions."""
        names = tuple(v.name for v in model.variables)
        return cls(names, (PolicyRule(tuple(zip(names, key)), tuple(actions.items())) for key, actions in table.items()))


def read_policy(path: str | Path, model: Model | None = None,
                document: tuple[dict[str, Any], str] | None = None) -> tuple[Model, PolicyTable]:
    """The model and the rules of a policy file (full-state and partial-state rules).

    ``document`` is the file already read (``fileformat.read_document``), if it was.
    """
    p = str(path)
    doc, text = document or read_document(p, (POLICY_FORMAT,))
    model = model or load_problem_model(doc, p)
    rules = doc.get("rules")
    if not isinstance(rules, list):
        raise _error(p, text, ["rules"], "missing", "a list of {'holds': [ATOMS], 'not': [ATOMS], 'action': NAME} objects")
    out: list[PolicyRule] = []
    seen: dict[tuple, int] = {}
    vocab = _Vocabulary(model)
    for i, rule in enumerate(rules):
        where: list[str | int] = ["rules", i]
        if not isinstance(rule, dict) or not ("state" in rule or "holds" in rule or "not" in rule):
            raise _error(p, text, where, "not a rule", "{'holds': [ATOMS], 'not': [ATOMS], 'action': NAME or null}")
        named = _rule_values(rule, model, vocab, p, text, where)
        r = PolicyRule(named, tuple(_rule_actions(rule, model, p, text, where).items()), f"rules[{i}]")
        j = seen.setdefault(named, len(out))
        if j < len(out):
            if out[j].actions != r.actions:
                raise _error(p, text, where, "a second rule for the same state with other actions",
                             "one rule per state (a policy is a function)")
            continue
        out.append(r)
    return model, PolicyTable(tuple(v.name for v in model.variables), out)


class _Vocabulary:
    """What reading every rule of one model needs, made once: the variables by kind, and one
    ``(variable, value)`` pair object per Boolean value that every rule shares (a policy of 8,191
    full states over 4,097 atoms made 33 million pairs, 2 GB, and a set of names per rule)."""

    def __init__(self, model: Model):
        self.variables = model.variables
        self.bools = frozenset(v.name for v in model.variables if v.is_bool)
        self.ints = tuple(v for v in model.variables if not v.is_bool)
        self.int_names = frozenset(v.name for v in self.ints)
        self.pairs = {v.name: ((v.name, 0), (v.name, 1)) for v in model.variables if v.is_bool}
        self.all_bool = not self.ints
        self.triples = tuple((v.name, *self.pairs[v.name]) for v in model.variables if v.is_bool)


def _rule_values(rule: Mapping[str, Any], model: Model, vocab: _Vocabulary, p: str, text: str,
                 where: list[str | int]) -> tuple[tuple[str, int], ...]:
    """The (variable, value) pairs a rule names, in declaration order."""
    bools = vocab.bools
    full = "state" in rule
    if full and ("holds" in rule or "not" in rule):
        raise _error(p, text, where, "both 'state' and 'holds'/'not'", "a full state or a partial one")
    lists = {k: rule[k] for k in (("state",) if full else ("holds", "not")) if k in rule}
    for k, atoms in lists.items():
        if not isinstance(atoms, list):
            raise _error(p, text, where + [k], "not a list", "[ATOMS]")
        unknown = [a for a in atoms if not isinstance(a, str) or a not in bools]
        if unknown:
            raise _error(p, text, where + [k], f"{unknown[0]!r} is not a Boolean variable of {model.file}")
    true = set(lists.get("state", lists.get("holds", [])))
    false = set(lists.get("not", []))
    if true & false:
        raise _error(p, text, where, f"{sorted(true & false)[0]!r} is in both 'holds' and 'not'")
    values = rule.get("values") or {}
    if not isinstance(values, dict):
        raise _error(p, text, where, "'values' is not an object", "{NAME: INT}")
    missing = [v.name for v in vocab.ints if v.name not in values]
    if full and missing:
        raise _error(p, text, where, f"no value for the integer variable {missing[0]}",
                     "'values': {NAME: INT} for every integer variable")
    odd = [n for n in values if n not in vocab.int_names]
    if odd:
        raise _error(p, text, where + ["values"], f"{odd[0]!r} is not an integer variable of {model.file}")
    if full and vocab.all_bool:      # the common full state: one comprehension over the variables
        return tuple([one if n in true else zero for n, zero, one in vocab.triples])
    named = []
    pairs = vocab.pairs
    for v in vocab.variables:
        if v.is_bool:
            if full or v.name in true or v.name in false:
                named.append(pairs[v.name][v.name in true])
        elif v.name in values:
            x = values[v.name]
            if not isinstance(x, int) or isinstance(x, bool) or not v.lo <= x <= v.hi:
                raise _error(p, text, where, f"{v.name} = {x!r} is outside its domain", f"{v.lo}..{v.hi}")
            named.append((v.name, x))
    return tuple(named)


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
    """A positional policy (full or partial states -> actions) with the runtime's API."""

    kind = "policy"

    def __init__(self, model: Model, table: PolicyTable | Mapping[tuple, Mapping[str, str | None]],
                 recovery: str = "stop"):
        self.table = table if isinstance(table, PolicyTable) else PolicyTable.of_states(model, table)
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
        try:
            actions = self.table.actions_at(x)
        except AmbiguousRules as exc:
            raise self.Error(f"the policy is ambiguous in the state {x}: the rules {exc} match it with different actions") from None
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
