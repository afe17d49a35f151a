"""The runtime core: step an explicit controller and judge each input against the model's assumptions.

Standard library only, and no ``from __future__`` import: ``planners synthesize --to python``
copies this file verbatim into the exported module, so a robot runs the same code as
``planners.runtime``. Two parts:

* ``Rules``: the laws of the model that the environment promised to keep, as Python functions
  compiled from the ADLnE model (``planners.runtime.rules``): ``Init``, the domains, the
  inertial variables, every ``Assume``, the effects (outcomes and frames) of the system's
  actions and the preconditions and outcomes of every ``ENV`` tag (spec section 6,
  ``ENV_TRANS``). ``move_violations`` says, in words, which of them an input breaks.
* ``Machine``: the explicit Mealy machine (Slugs' ``--explicitStrategy``): a state is the
  world's values with the actions chosen there and the memory (the goal counter); an input (the
  world's next values) selects the successor, whose actions are the answer. An input that is no
  successor is an assumption violation, handled by the recovery policy: ``stop`` raises
  ``AssumptionViolation``; ``reenter`` continues from a state of the machine with the values
  just seen, when there is one (every state of the machine is winning), as Slugs'
  ``--simpleRecovery`` does, and raises otherwise.
"""

import json
import random
import sys
from collections import namedtuple
from types import MappingProxyType
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

RECOVERY_POLICIES = ("stop", "reenter")

def check_recovery(recovery: str) -> None:
    """Refuse a recovery policy other than ``RECOVERY_POLICIES``."""
    if recovery not in RECOVERY_POLICIES:
        raise ValueError(f"recovery must be one of {', '.join(RECOVERY_POLICIES)}, not {recovery!r}")


ControllerState = namedtuple("ControllerState", "values actions memory steps")
ControllerState.__doc__ = "Where a controller is: the values it last read, the actions it chose, its memory, steps taken."


class ControllerError(Exception):
    """The controller cannot answer: a missing value, an incomplete controller, a state outside its strategy."""


class AssumptionViolation(ControllerError):
    """The environment broke its promise: the input is not allowed by the assumptions; ``reasons`` says which."""

    def __init__(self, reasons: Sequence[str], inputs: Mapping[str, Any], previous: Optional[Mapping[str, int]] = None):
        self.reasons = tuple(reasons)
        self.inputs = dict(inputs)
        self.previous = dict(previous) if previous is not None else None
        where = "the initial state" if previous is None else "the input"
        super().__init__(f"{where} breaks the assumptions: " + "; ".join(self.reasons))


def values_of(names: Sequence[str], inputs: Mapping[str, Any], error: type = ControllerError) -> tuple:
    """The values of ``names`` in ``inputs``, in that order; a missing one raises ``error``."""
    try:
        return tuple([inputs[name] for name in names])
    except KeyError as exc:
        raise error(f"the inputs give no value to {exc.args[0]}") from None


class Step:
    """One answer: each SYS tag's action (None: idle), the action variables' values, the memory after it.

    ``note`` is empty for an ordinary step; otherwise it says what was unusual (a recovery, a
    replanning, a wait). The mappings are read-only: one ``Step`` may be shared by many calls.
    """

    __slots__ = ("actions", "outputs", "memory", "note")

    def __init__(self, actions: Mapping[str, Optional[str]], outputs: Mapping[str, int], memory: Any, note: str = ""):
        self.actions = MappingProxyType(dict(actions))
        self.outputs = MappingProxyType(dict(outputs))
        self.memory = memory
        self.note = note

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Step):
            return NotImplemented
        return (dict(self.actions), dict(self.outputs), self.memory, self.note) == \
            (dict(other.actions), dict(other.outputs), other.memory, other.note)

    def __repr__(self) -> str:
        note = f", note={self.note!r}" if self.note else ""
        return f"Step(actions={dict(self.actions)!r}, memory={self.memory!r}{note})"

    def as_dict(self) -> Dict[str, Any]:
        """JSON-ready form."""
        out = {"actions": dict(self.actions), "outputs": dict(self.outputs), "memory": self.memory}
        if self.note:
            out["note"] = self.note
        return out


# ---------------------------------------------------------------------------------------------
# the model's rules
#
# A conjunct is (text, reads, fn): its ADLnE text, the names it reads ("x" now, "x'" next), and
# fn(s, n) -> bool over the current values s and the next values n.


def _values_text(reads: Sequence[str], s: Mapping[str, int], n: Optional[Mapping[str, int]]) -> str:
    parts = []
    for r in reads:
        env = n if r.endswith("'") else s
        name = r[:-1] if r.endswith("'") else r
        if env is not None and name in env:
            parts.append(f"{r} is {env[name]}")
    return ", ".join(parts)


def false_conjuncts(conjuncts: Sequence[tuple], s: Mapping[str, int], n: Optional[Mapping[str, int]] = None) -> List[str]:
    """Each false conjunct as ``TEXT is false (x is 3, y' is 4)``."""
    out = []
    for text, reads, fn in conjuncts:
        if not fn(s, n):
            out.append(f"{text} is false ({_values_text(reads, s, n)})")
    return out


def _all(conjuncts: Sequence[tuple], s: Mapping[str, int], n: Optional[Mapping[str, int]] = None) -> bool:
    for _text, _reads, fn in conjuncts:
        if not fn(s, n):
            return False
    return True


class Rules:
    """The laws an input must keep (``ENV_INIT`` and ``ENV_TRANS`` of spec section 6), compiled to Python.

    ``spec`` is the dictionary that ``planners.runtime.rules.rules_source`` writes: variables
    ``(name, lo, hi, is_bool)``, ``inertial`` names, ``init`` conjuncts, ``assumes`` as
    ``(label, conjuncts)``, and ``tags`` as ``(tag, is_sys, written state variables, actions)``
    with each action ``(name, number, precondition clauses, domain guard, outcomes)`` and each
    outcome ``(conjuncts, frame)``.
    """

    def __init__(self, spec: Mapping[str, Any]):
        self.file = spec["file"]
        self.variables = tuple(spec["variables"])
        self.names = tuple(v[0] for v in self.variables)
        self.inertial = tuple(spec["inertial"])
        self.init = tuple(spec["init"])
        self.init_label = spec["init_label"]
        self.assumes = tuple(spec["assumes"])
        self.tags = tuple(spec["tags"])
        self.sys_tags = tuple(t[0] for t in self.tags if t[1])
        self._actions = {a[0]: (t, a) for t in self.tags for a in t[3]}

    # --- single checks ---------------------------------------------------------------------
    def domain_violations(self, values: Mapping[str, Any]) -> List[str]:
        """Missing variables and values outside their domains."""
        out = []
        for name, lo, hi, is_bool in self.variables:
            if name not in values:
                out.append(f"no value for {name}")
                continue
            v = values[name]
            domain = "bool" if is_bool else f"{lo}..{hi}"
            if not isinstance(v, int):
                out.append(f"{name} = {v!r} is not an integer (its domain is {domain})")
            elif not lo <= v <= hi:
                out.append(f"{name} = {v!r} is outside its domain {domain}")
        return out

    def init_violations(self, s: Mapping[str, int]) -> List[str]:
        """Why ``s`` is not an initial state (empty: ``Init`` holds)."""
        bad = self.domain_violations(s)
        if bad:
            return bad
        false = false_conjuncts(self.init, s)
        return [f"{self.init_label} is false: " + ", ".join(false)] if false else []

    def enabled(self, s: Mapping[str, int]) -> Dict[str, Tuple[str, ...]]:
        """For each SYS tag, its actions whose ``PRE*`` holds at ``s`` (by number)."""
        out = {}
        for tag, is_sys, _writes, actions in self.tags:
            if is_sys:
                out[tag] = tuple(a[0] for a in actions if self._pre_star(a, s))
        return out

    def _pre_star(self, action: tuple, s: Mapping[str, int]) -> bool:
        return self._pre(action, s) and _all(action[3], s)

    @staticmethod
    def _pre(action: tuple, s: Mapping[str, int]) -> bool:
        return any(_all(clause, s) for clause in action[2])

    # --- one transition --------------------------------------------------------------------
    def move_violations(self, s: Mapping[str, int], actions: Mapping[str, Optional[str]],
                        n: Mapping[str, Any]) -> List[str]:
        """Why the environment may not move from ``s`` to ``n`` after the system chose ``actions``.

        Empty when the move keeps every assumption. The checks follow ``ENV_TRANS``: domains,
        inertial variables, every ``Assume``, the chosen ``SYS`` actions' effects (or the idle
        frame), and one enabled action with one outcome for every ``ENV`` tag.
        """
        bad = self.domain_violations(n)
        if bad:
            return bad
        out = []
        for name in self.inertial:
            if n[name] != s[name]:
                out.append(f"{name} never changes (no action writes it), but it went from {s[name]} to {n[name]}")
        for label, conjuncts in self.assumes:
            false = false_conjuncts(conjuncts, s, n)
            if false:
                out.append(f"{label} is false: " + ", ".join(false))
        for tag, is_sys, writes, acts in self.tags:
            why = self._sys_why(tag, writes, acts, actions.get(tag), s, n) if is_sys \
                else self._env_why(tag, acts, s, n)
            if why:
                out.append(why)
        return out

    @staticmethod
    def _outcome_why(outcome: tuple, s: Mapping[str, int], n: Mapping[str, int]) -> str:
        conjuncts, frame = outcome
        false = false_conjuncts(conjuncts, s, n)
        moved = [f"{v} went from {s[v]} to {n[v]} (it keeps its value)" for v in frame if n[v] != s[v]]
        return ", ".join(false + moved)

    def _sys_why(self, tag: str, writes: Sequence[str], acts: Sequence[tuple], chosen: Optional[str],
                 s: Mapping[str, int], n: Mapping[str, int]) -> str:
        if chosen is None:
            moved = [f"{v} went from {s[v]} to {n[v]}" for v in writes if n[v] != s[v]]
            return f"{tag} was idle, so what it writes keeps its value, but " + ", ".join(moved) if moved else ""
        action = next((a for a in acts if a[0] == chosen), None)
        if action is None:
            return f"{tag} has no action {chosen!r}"
        whys = [self._outcome_why(o, s, n) for o in action[4]]
        if any(not w for w in whys):
            return ""
        if len(whys) == 1:
            return f"{tag} did {chosen}, but its effect did not happen: {whys[0]}"
        listed = "; ".join(f"outcome {i}: {w}" for i, w in enumerate(whys, 1))
        return f"{tag} did {chosen}, but none of its {len(whys)} outcomes happened ({listed})"

    def _env_why(self, tag: str, acts: Sequence[tuple], s: Mapping[str, int], n: Mapping[str, int]) -> str:
        enabled = [a for a in acts if self._pre(a, s)]
        for a in enabled:
            if any(not self._outcome_why(o, s, n) for o in a[4]):
                return ""
        for a in acts:
            if a not in enabled and any(not self._outcome_why(o, s, n) for o in a[4]):
                clauses = [", ".join(false_conjuncts(c, s)) for c in a[2]]
                return (f"{tag} moved as its action {a[0]} does, but the precondition of {a[0]} is false: "
                        + "; ".join(clauses))
        if not enabled:
            return f"{tag} has no enabled action (the environment is stuck)"
        listed = "; ".join(f"{a[0]}: " + " | ".join(self._outcome_why(o, s, n) for o in a[4]) for a in enabled)
        return f"no enabled action of {tag} gives this move ({listed})"


# ---------------------------------------------------------------------------------------------
# the explicit machine


class Machine:
    """An explicit controller: ``reset``, ``step(inputs)``, ``state``, ``enabled_actions``, ``allowed_inputs``.

    ``table`` holds ``variables`` (names), ``tags`` and ``outputs`` (the action variable of each
    tag), ``actions`` (per tag, the action names by number; 0 is None, idle), and per state
    ``values`` (tuples in ``variables`` order), ``choice`` (action numbers, one per tag),
    ``memory`` (the goal counter) and ``next`` (successor ids); ``initial`` lists the states a
    run starts in (one per initial state of the world).
    """

    Error = ControllerError
    Violation = AssumptionViolation
    kind = "explicit"

    def __init__(self, table: Mapping[str, Any], rules: Optional[Rules] = None, recovery: str = "stop"):
        check_recovery(recovery)
        self.recovery = recovery
        self.variables = tuple(table["variables"])
        self.tags = tuple(table["tags"])
        self.outputs = tuple(table["outputs"])
        self.names = {t: tuple(table["actions"][t]) for t in self.tags}
        self._values = table["values"]
        self._choice = table["choice"]
        self._memory = table["memory"]
        self._next = table["next"]
        self._initial = tuple(table["initial"])
        self._rules = rules
        self._entry = {self._values[i]: i for i in self._initial}
        self._succ: List[Optional[Dict[tuple, int]]] = [None] * len(self._values)
        self._steps: List[Optional[Step]] = [None] * len(self._values)
        self._by_values: Optional[Dict[tuple, List[int]]] = None
        self._node: Optional[int] = None
        self._count = 0

    def __len__(self) -> int:
        return len(self._values)

    @property
    def rules(self) -> Optional[Rules]:
        """The model's assumptions (None: inputs outside them cannot be explained)."""
        return self._rules

    # --- the API ---------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the start: the next ``step`` reads an initial state."""
        self._node = None
        self._count = 0

    def step(self, inputs: Mapping[str, Any]) -> Step:
        """The answer to the world's current values ``inputs`` (a value for every variable)."""
        key = values_of(self.variables, inputs, self.Error)
        node = self._node
        if node is None:
            nxt = self._entry.get(key)
        else:
            succ = self._succ[node]
            if succ is None:
                succ = self._succ[node] = {self._values[m]: m for m in self._next[node]}
            nxt = succ.get(key)
        if nxt is None:
            nxt, note = self._unexpected(key, inputs)
            self._node = nxt
            self._count += 1
            return self._make_step(nxt, note)
        self._node = nxt
        self._count += 1
        found = self._steps[nxt]
        return found if found is not None else self._make_step(nxt)

    @property
    def state(self) -> Optional[ControllerState]:
        """Where the controller is (None before the first step)."""
        if self._node is None:
            return None
        i = self._node
        return ControllerState(dict(zip(self.variables, self._values[i])), self._actions_of(i),
                               self._memory[i], self._count)

    def enabled_actions(self) -> Dict[str, Tuple[str, ...]]:
        """For each SYS tag, the actions whose precondition holds in the current state."""
        if self._node is None:
            raise self.Error("no current state: call step first")
        rules = self.rules
        if rules is None:
            raise self.Error("this controller was loaded without its model: it cannot evaluate preconditions")
        return rules.enabled(dict(zip(self.variables, self._values[self._node])))

    def allowed_inputs(self) -> List[Dict[str, int]]:
        """The inputs the controller answers next (the initial states before the first step)."""
        ids = self._initial if self._node is None else self._next[self._node]
        return [dict(zip(self.variables, self._values[m])) for m in ids]

    # --- pure transitions (for checkers and adapters) --------------------------------------
    def entry(self, values: Sequence[int]) -> Optional[int]:
        """The state a run starts in from ``values`` (in ``variables`` order), or None."""
        return self._entry.get(tuple(values))

    def successor(self, node: int, values: Sequence[int]) -> Optional[int]:
        """The successor of state ``node`` for the input ``values``, or None."""
        for m in self._next[node]:
            if self._values[m] == tuple(values):
                return m
        return None

    def answer(self, node: int) -> Step:
        """The step a run takes on entering state ``node``."""
        return self._steps[node] or self._make_step(node)

    # --- internals -------------------------------------------------------------------------
    def _actions_of(self, i: int) -> Dict[str, Optional[str]]:
        return {t: self.names[t][k] for t, k in zip(self.tags, self._choice[i])}

    def _make_step(self, i: int, note: str = "") -> Step:
        step = Step(self._actions_of(i), dict(zip(self.outputs, self._choice[i])), self._memory[i], note)
        if not note:
            self._steps[i] = step
        return step

    def _unexpected(self, key: tuple, inputs: Mapping[str, Any]) -> Tuple[int, str]:
        values = dict(zip(self.variables, key))
        previous = None if self._node is None else dict(zip(self.variables, self._values[self._node]))
        reasons = self._why(values, previous)
        violation = self.Violation(reasons, inputs, previous)
        if self.recovery == "stop":
            raise violation
        target = self._reentry(key)
        if target is None:
            raise self.Violation(reasons + ["no recovery: no state of the controller has these values "
                                            "(an explicit controller holds only the states its strategy "
                                            "reaches; a symbolic one covers the whole winning region)"],
                                 inputs, previous)
        return target, "re-entered the strategy after an assumption violation: " + "; ".join(reasons)

    def _why(self, values: Dict[str, Any], previous: Optional[Dict[str, int]]) -> List[str]:
        rules = self.rules
        if previous is None:
            if rules is None:
                return [f"{values} is not an initial state of this controller"]
            reasons = rules.init_violations(values)
            if not reasons:
                raise self.Error(f"the initial state {values} is allowed by Init but this controller does not "
                                 f"start there (it is outside the winning region, or the controller is incomplete)")
            return reasons
        if rules is None:
            return [f"the controller expects no input {values} after {previous} (loaded without its model, "
                    f"it cannot say which assumption was broken)"]
        choice = self._actions_of(self._node)  # type: ignore[arg-type]
        reasons = rules.move_violations(previous, choice, values)
        if not reasons:
            raise self.Error(f"the input {values} keeps every assumption, but the controller has no answer "
                             f"to it from state {self._node}: the controller is incomplete (planners verify rejects it)")
        return reasons

    def _reentry(self, key: tuple) -> Optional[int]:
        if self._by_values is None:
            index: Dict[tuple, List[int]] = {}
            for i, v in enumerate(self._values):
                index.setdefault(v, []).append(i)
            self._by_values = index
        found = self._by_values.get(key)
        if not found:
            return None
        goal = self._memory[self._node] if self._node is not None else 0
        return min(found, key=lambda i: (self._memory[i] != goal, self._memory[i], i))


def serve(machine: Machine, lines: Any, out: Any) -> None:
    """A JSON-lines driver: each line is the inputs (an object), ``"reset"``; each answer one line."""
    for line in lines:
        line = line.strip()
        if not line:
            continue
        try:
            request = json.loads(line)
            if request == "reset":
                machine.reset()
                answer: Dict[str, Any] = {"reset": True}
            else:
                answer = machine.step(request).as_dict()
        except (ControllerError, ValueError) as exc:
            answer = {"error": str(exc), "kind": type(exc).__name__}
        out.write(json.dumps(answer) + "\n")
        out.flush()


def random_walk(machine: Machine, steps: int, seed: int = 0) -> List[Step]:
    """``steps`` steps on inputs chosen at random among those the controller answers (a smoke test)."""
    rng = random.Random(seed)
    machine.reset()
    out = []
    for _ in range(steps):
        options = machine.allowed_inputs()
        if not options:
            break
        out.append(machine.step(rng.choice(options)))
    return out


def main(machine: Machine) -> None:
    """``python controller.py``: serve JSON lines on stdin/stdout."""
    serve(machine, sys.stdin, sys.stdout)
