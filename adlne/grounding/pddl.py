"""The grounded task as a propositional STRIPS domain and problem that pyperplan and Fast Downward read.

Every atom is a 0-ary predicate; a negative precondition (or negative goal) on ``p`` is compiled
away with a complement atom ``not-p`` that every operator keeps up to date (Gazen & Knoblock
1997). Names are sanitised to PDDL identifiers (lower case, unique).
"""

from __future__ import annotations

import re

from .task import GroundTask

_TRANS = str.maketrans({"[": "_", "]": "", "=": "-", "{": "__", "}": "", ",": "_", "#": "-o",
                        "'": "-p", "<": "", ">": "", " ": "_", ".": "_"})


def _sanitise(name: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9_-]", "_", name.translate(_TRANS).lower()) or "x"
    if not base[0].isalpha():
        base = "a" + base
    out, k = base, 1
    while out in taken:
        k += 1
        out = f"{base}-{k}"
    taken.add(out)
    return out


def pddl_names(task: GroundTask) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The PDDL names of the atoms and of the operators (index for index)."""
    taken: set[str] = set()
    atoms = tuple(_sanitise(a, taken) for a in task.atoms)
    ops = tuple(_sanitise(op.name, taken) for op in task.operators)
    return atoms, ops


def to_pddl(task: GroundTask, costs: bool = False) -> tuple[str, str]:
    """``(domain_text, problem_text)``; ``costs`` adds ``:action-costs`` with each operator's cost."""
    atoms, ops = pddl_names(task)
    negated = set(task.goal_neg)
    for op in task.operators:
        negated |= op.pre_neg
    taken = set(atoms) | set(ops)
    comp = {a: _sanitise("not-" + atoms[a], taken) for a in sorted(negated)}
    name = _sanitise(task.name or "task", set())
    reqs = ":strips" + (" :action-costs" if costs else "")
    lines = [f"(define (domain {name})", f"  (:requirements {reqs})", "  (:predicates"]
    lines += [f"    ({p})" for p in atoms] + [f"    ({p})" for p in comp.values()]
    lines.append("  )")
    if costs:
        lines.append("  (:functions (total-cost) - number)")
    for op, op_name in zip(task.operators, ops):
        pre = [f"({atoms[a]})" for a in sorted(op.pre_pos)] + [f"({comp[a]})" for a in sorted(op.pre_neg)]
        eff = [f"({atoms[a]})" for a in sorted(op.add)] + [f"(not ({atoms[a]}))" for a in sorted(op.delete)]
        eff += [f"(not ({comp[a]}))" for a in sorted(op.add) if a in comp]
        eff += [f"({comp[a]})" for a in sorted(op.delete) if a in comp]
        if costs:
            eff.append(f"(increase (total-cost) {op.cost})")
        lines.append(f"  (:action {op_name}")
        lines.append(f"    :parameters ()")
        lines.append(f"    :precondition (and {' '.join(pre)})")
        lines.append(f"    :effect (and {' '.join(eff)}))")
    lines.append(")")
    init = [f"({atoms[a]})" for a in sorted(task.initial)]
    init += [f"({c})" for a, c in comp.items() if a not in task.initial]
    if costs:
        init.append("(= (total-cost) 0)")
    goal = [f"({atoms[a]})" for a in sorted(task.goal_pos)] + [f"({comp[a]})" for a in sorted(task.goal_neg)]
    problem = [f"(define (problem {name}-problem)", f"  (:domain {name})",
               "  (:init " + " ".join(init) + ")", "  (:goal (and " + " ".join(goal) + "))"]
    if costs:
        problem.append("  (:metric minimize (total-cost))")
    problem.append(")")
    return "\n".join(lines) + "\n", "\n".join(problem) + "\n"
