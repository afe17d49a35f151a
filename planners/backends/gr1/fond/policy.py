"""A solution of the explicit search as a policy over partial states, and its two file formats.

The search's policy maps quotient nodes (states up to their live atoms: those that an operator
relaxed-reachable from the state, or the goal, reads) to operators. A policy file lists, for
each class of states reachable under the policy, a rule: the live atoms that are true, those
that are false, and the action taken there; every other atom may have any value (a state takes
the action of the matching rule that names the most atoms: ``planners.runtime.policy``).
``policy_states`` makes those rules; ``policy_json`` writes the runtime's ``planners-policy``
JSON, ``policy_text`` a readable text in the spirit of PRP's ``policy.out`` (``If holds:`` the
true atoms, ``If not:`` the false ones, ``Execute:`` the action).

The rules are the classes of ``(live atoms, their values)`` reached from the initial state under
the policy. When the search kept liveness on, those are its own nodes. When it gave liveness up
(every readable atom counts: it found nothing dead), the rules are the full states reachable
under the policy (``full_policy_states``) unless they outnumber the nodes ``FULL_PER_NODE``
times; then a node's class is found by the relaxed analysis of its state (a millisecond-scale
cost per node, which is why it is not the default there), and two nodes of one class that take
different operators would make the class's rule a choice the search did not check: the policy
is then written over full states after all.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections import deque
from pathlib import Path
from typing import Any, Callable, NamedTuple

from adlne.errors import TooLargeError
from adlne.limits import Deadline
from adlne.model import Model

from .compiled import Compiled, bits
from .explicit import ExplicitSearch, Solution

log = logging.getLogger(__name__)

MAX_POLICY_STATES = 200_000
FULL_PER_NODE = 4         # liveness off: full states are written while they are at most this many per node
TEXT_HEADER = "; planners FOND policy"


class Rule(NamedTuple):
    """One rule: the atoms it names (a mask), the true ones among them (a mask), the operator."""

    named: int
    true: int
    op: int


def policy_states(search: ExplicitSearch, sol: Solution, deadline: Deadline,
                  limit: int = MAX_POLICY_STATES) -> list[Rule]:
    """The rules of the policy over partial states (see the module docstring), breadth first."""
    c: Compiled = search.c
    g = search.g
    classes: dict[int, tuple[int, int]] = {}

    def class_of(node: int) -> tuple[int, int]:
        found = classes.get(node)
        if found is None:
            live = g.live[node] if exact_nodes else c.analyse(g.raw[node], True).live
            found = classes[node] = (live, g.raw[node] & live)
        return found

    exact_nodes = search.stats.liveness and not search.blind
    if not exact_nodes:                   # liveness given up: the full states, unless they multiply
        try:
            full = full_policy_states(search, sol, deadline, min(limit, FULL_PER_NODE * len(sol.policy) + 1000))
        except TooLargeError:
            log.info("the full states multiply: the policy is written over the live classes of its nodes")
        else:
            return [Rule(c.full, t, o) for t, o in full]
    rules: dict[tuple[int, int], int] = {}

    def visit(s: int, node: int, op: int) -> bool:
        key = class_of(node)
        known = rules.get(key)
        if known is not None:
            if known != op:
                raise _MixedClass
            return False                  # the class is expanded from its first state (a bisimulation)
        rules[key] = op
        if len(rules) > limit:
            raise TooLargeError(f"the policy has more than {limit} rules; it is not written")
        return True

    try:
        _walk(search, sol, deadline, visit)
    except _MixedClass:
        log.info("two nodes of one live class take different operators: the policy is written over full states")
        return [Rule(c.full, t, o) for t, o in full_policy_states(search, sol, deadline, limit)]
    return [Rule(named, true, op) for (named, true), op in rules.items()]


class _MixedClass(Exception):
    """Two states of one live class take different operators under the policy."""


def _walk(search: ExplicitSearch, sol: Solution, deadline: Deadline,
          visit: Callable[[int, int, int], bool]) -> None:
    """Breadth first over the non-goal states reachable under the policy; ``visit(state, node,
    operator)`` says whether to expand the state."""
    c: Compiled = search.c
    seen = {c.init}
    queue = deque([c.init])
    expanded = 0
    while queue:
        s = queue.popleft()
        if c.is_goal(s):
            continue
        node = search.node(s)
        op = sol.policy.get(node)
        assert op is not None, "every state reachable under the policy is in a policy node"
        if not visit(s, node, op):
            continue
        expanded += 1
        if not expanded & 1023:           # counted per expansion: ``len(seen)`` can step over 1024k
            deadline.check("writing the policy")
        for o in c.outcomes[op]:
            t = o.apply(s)
            if t not in seen:
                seen.add(t)
                queue.append(t)


def full_policy_states(search: ExplicitSearch, sol: Solution, deadline: Deadline,
                       limit: int = MAX_POLICY_STATES) -> list[tuple[int, int]]:
    """``(state mask, operator)`` for every non-goal state reachable under the policy, breadth first."""
    out: list[tuple[int, int]] = []

    def visit(s: int, node: int, op: int) -> bool:
        out.append((s, op))
        if len(out) > limit:
            raise TooLargeError(f"the policy covers more than {limit} states; it is not written")
        return True

    _walk(search, sol, deadline, visit)
    return out


def _problem_block(model: Model, domain_file: str = "") -> dict[str, Any]:
    block: dict[str, Any] = {"file": model.file, "domain": model.domain}
    if domain_file:
        block["domain_file"] = domain_file
    try:
        block["sha256"] = hashlib.sha256(Path(model.file).read_bytes()).hexdigest()
    except OSError:
        pass                    # an unreadable file gets no checksum; the name still identifies it
    return block


def _rule_lists(c: Compiled, r: Rule) -> tuple[list[str], list[str]]:
    atoms = c.task.atoms
    return [atoms[a] for a in bits(r.true)], [atoms[a] for a in bits(r.named & ~r.true)]


def policy_json(c: Compiled, rules: list[Rule], model: Model, solution: str) -> str:
    """The ``planners-policy`` JSON text (one rule per line; the problem named, not embedded)."""
    ops = c.task.operators
    partial = any(r.named != c.full for r in rules)
    head = {"format": "planners-policy", "version": 1, "solution": solution,
            "states": "partial" if partial else "full", "problem": _problem_block(model)}
    lines = ["{"] + [f"{json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()] + ['"rules": [']
    body = []
    for r in rules:
        true, false = _rule_lists(c, r)
        row = {"holds": true, "not": false} if partial else {"state": true}
        body.append(json.dumps({**row, "action": ops[r.op].name}))
    lines.append(",\n".join(body))
    lines.append("]}")
    return "\n".join(lines) + "\n"


def policy_text(c: Compiled, rules: list[Rule], model: Model, solution: str) -> str:
    """PRP-style text: a header of comments, then ``If holds:`` / ``If not:`` / ``Execute:`` rules."""
    ops = c.task.operators
    partial = any(r.named != c.full for r in rules)
    if partial:
        about = ["; each rule: the atoms true (If holds) and false (If not) in a partial state, and the action;",
                 "; a state matches a rule when it agrees with it on every atom the rule names, and takes the",
                 "; action of the matching rule that names the most atoms; a goal state needs no rule"]
    else:
        about = ["; each rule: the state's true atoms (every other atom is false) and the action taken there;",
                 "; a goal state needs no rule"]
    lines = [f"{TEXT_HEADER} ({solution}) for {model.file}: {len(rules)} {'rules' if partial else 'states'}",
             *about, ""]
    for r in rules:
        op = ops[r.op]
        true, false = _rule_lists(c, r)
        lines.append("If holds: " + " ".join(true))
        if partial:
            lines.append("If not: " + " ".join(false))
        lines.append(f"Execute: {op.name}" + (f"  ; {op.source_name}" if op.source_name else ""))
        lines.append("")
    return "\n".join(lines)


def write_policy(path: str, c: Compiled, rules: list[Rule], model: Model, solution: str) -> None:
    """JSON when ``path`` ends with ``.json``, text otherwise."""
    text = (policy_json if path.endswith(".json") else policy_text)(c, rules, model, solution)
    from planners.runtime.fileformat import write_text

    write_text(path, text)
