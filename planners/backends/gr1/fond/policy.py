"""A solution of the explicit search as a policy over full states, and its two file formats.

The search's policy maps quotient nodes (states up to their live atoms) to operators; a policy
file maps every state reachable under it from the initial state, as its true atoms, to the
action taken there (the states of ``planners.runtime.policy``'s format). ``policy_states``
enumerates those states on the task's own successor function; ``policy_json`` writes the
runtime's ``planners-policy`` JSON, ``policy_text`` a readable text in the spirit of PRP's
``policy.out`` (``If holds:`` the true atoms, every other atom false; ``Execute:`` the action).
"""

from __future__ import annotations

import hashlib
import json
from collections import deque
from pathlib import Path
from typing import Any

from adlne.errors import TooLargeError
from adlne.limits import Deadline
from adlne.model import Model

from .compiled import Compiled, bits
from .explicit import ExplicitSearch, Solution

MAX_POLICY_STATES = 200_000
TEXT_HEADER = "; planners FOND policy"


def policy_states(search: ExplicitSearch, sol: Solution, deadline: Deadline,
                  limit: int = MAX_POLICY_STATES) -> list[tuple[int, int]]:
    """``(state mask, operator)`` for every non-goal state reachable under the policy, breadth first."""
    c: Compiled = search.c
    out: list[tuple[int, int]] = []
    seen = {c.init}
    queue = deque([c.init])
    while queue:
        s = queue.popleft()
        if c.is_goal(s):
            continue
        node = search.node(s)
        op = sol.policy.get(node)
        assert op is not None, "every state reachable under the policy is in a policy node"
        out.append((s, op))
        if len(out) > limit:
            raise TooLargeError(f"the policy covers more than {limit} states; it is not written")
        if not len(out) & 1023:
            deadline.check("writing the policy")
        for o in c.outcomes[op]:
            t = o.apply(s)
            if t not in seen:
                seen.add(t)
                queue.append(t)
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


def policy_json(c: Compiled, rules: list[tuple[int, int]], model: Model, solution: str) -> str:
    """The ``planners-policy`` JSON text (one rule per line; the problem named, not embedded)."""
    atoms, ops = c.task.atoms, c.task.operators
    head = {"format": "planners-policy", "version": 1, "solution": solution,
            "problem": _problem_block(model)}
    lines = ["{"] + [f"{json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()] + ['"rules": [']
    body = [json.dumps({"state": [atoms[a] for a in bits(s)], "action": ops[o].name}) for s, o in rules]
    lines.append(",\n".join(body))
    lines.append("]}")
    return "\n".join(lines) + "\n"


def policy_text(c: Compiled, rules: list[tuple[int, int]], model: Model, solution: str) -> str:
    """PRP-style text: a header of comments, then ``If holds:`` / ``Execute:`` pairs."""
    atoms, ops = c.task.atoms, c.task.operators
    lines = [f"{TEXT_HEADER} ({solution}) for {model.file}: {len(rules)} states",
             "; each rule: the state's true atoms (every other atom is false) and the action taken there;",
             "; a goal state needs no rule", ""]
    for s, o in rules:
        op = ops[o]
        lines.append("If holds: " + " ".join(atoms[a] for a in bits(s)))
        lines.append(f"Execute: {op.name}" + (f"  ; {op.source_name}" if op.source_name else ""))
        lines.append("")
    return "\n".join(lines)


def write_policy(path: str, c: Compiled, rules: list[tuple[int, int]], model: Model, solution: str) -> None:
    """JSON when ``path`` ends with ``.json``, text otherwise."""
    text = (policy_json if path.endswith(".json") else policy_text)(c, rules, model, solution)
    from planners.runtime.fileformat import write_text

    write_text(path, text)
