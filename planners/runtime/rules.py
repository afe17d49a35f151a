"""The model's assumptions as Python source: what ``core.Rules`` evaluates to judge an input.

``rules_source(model)`` writes the dictionary ``RULES`` (a Python expression made of literals and
lambdas, standard library only): the variables and their domains, the inertial variables,
``Init``, every ``Assume`` (and ``ENV`` law-3 tag), and per action tag the preconditions, the
domain guard of ``PRE*`` and the outcomes with their frames (spec section 6, ``ENV_TRANS``). Each
formula is split into its top-level conjuncts so that a violation names the false part and the
values it read. The same source is written into an exported controller module and compiled here
by ``rules_for``, so the two cannot differ; ``tests/runtime`` checks it against the reference
semantics' ``adlne.expr.holds``.
"""

from __future__ import annotations

from typing import Any, Mapping

from adlne.expr import (And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Or, Var,
                        to_text, walk)
from adlne.model import Action, Model, VarKind, is_sys_tag
from adlne.semantics.state import conjuncts

from .core import Rules

_CMP = {"=": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}


def py_int(e: IntExpr | BoolConst) -> str:
    """An integer expression as Python over ``s`` (current values) and ``n`` (next values)."""
    if isinstance(e, Const):
        return str(e.value)
    if isinstance(e, BoolConst):
        return "1" if e.value else "0"
    if isinstance(e, Var):
        return f"{'n' if e.primed else 's'}[{e.name!r}]"
    if isinstance(e, Arith):
        return f"({py_int(e.left)} {e.op} {py_int(e.right)})"
    raise TypeError(f"not an integer expression: {e!r}")


def py_formula(f: Formula) -> str:
    """A formula as a Python Boolean expression over ``s`` and ``n``."""
    if isinstance(f, BoolConst):
        return "True" if f.value else "False"
    if isinstance(f, Var):
        return f"({py_int(f)} != 0)"
    if isinstance(f, Cmp):
        return f"({py_int(f.left)} {_CMP[f.op]} {py_int(f.right)})"  # type: ignore[arg-type]
    if isinstance(f, Not):
        return f"(not {py_formula(f.arg)})"
    if isinstance(f, And):
        return "(" + " and ".join(py_formula(a) for a in f.args) + ")" if f.args else "True"
    if isinstance(f, Or):
        return "(" + " or ".join(py_formula(a) for a in f.args) + ")" if f.args else "False"
    if isinstance(f, Implies):
        return f"((not {py_formula(f.left)}) or {py_formula(f.right)})"
    if isinstance(f, Iff):
        return f"({py_formula(f.left)} == {py_formula(f.right)})"
    raise TypeError(f"not a formula: {f!r}")


def _reads(f: Formula) -> tuple[str, ...]:
    seen: dict[str, None] = {}
    for node in walk(f):
        if isinstance(node, Var):
            seen.setdefault(node.name + ("'" if node.primed else ""), None)
    return tuple(seen)


def _conjuncts(f: Formula, indent: str) -> str:
    parts = [c for c in conjuncts(f) if c != BoolConst(True)]
    if not parts:
        return "()"
    items = [f"{indent}    ({to_text(c)!r}, {_reads(c)!r}, lambda s, n: {py_formula(c)})," for c in parts]
    return "(\n" + "\n".join(items) + f"\n{indent})"


def _where(pos: Any) -> str:
    return f" ({pos})" if getattr(pos, "line", 0) else ""


def _action(model: Model, a: Action, indent: str, rank: Mapping[str, int]) -> str:
    clauses = ", ".join(_conjuncts(c.formula, indent + "    ") for c in a.precondition)
    outcomes = []
    for o in a.outcomes:
        frame = tuple(sorted(model.frame(a.tag, o), key=rank.__getitem__))
        outcomes.append(f"({_conjuncts(o.formula, indent + '    ')}, {frame!r})")
    return (f"{indent}({a.name!r}, {a.number},\n{indent} ({clauses},),\n"
            f"{indent} {_conjuncts(a.domain_guard, indent)},\n{indent} ({', '.join(outcomes)},)),")


def rules_source(model: Model) -> str:
    """The Python expression of the ``RULES`` dictionary for ``model`` (standard library only)."""
    order = [v.name for v in model.variables]
    rank = {name: k for k, name in enumerate(order)}     # declaration order, looked up per frame
    variables = tuple((v.name, v.lo, v.hi, v.is_bool) for v in model.variables)
    assumes = []
    for c in model.assumptions:
        label = f"{c.origin}{_where(c.pos)}"
        assumes.append(f"    ({label!r}, {_conjuncts(c.formula, '    ')}),")
    tags = []
    for tag in model.tags:
        writes = tuple(n for n in order if n in model.tag_writes.get(tag, frozenset())
                       and model.var[n].kind is VarKind.STATE)
        acts = "\n".join(_action(model, a, "      ", rank) for a in model.actions_of(tag))
        tags.append(f"    ({tag!r}, {is_sys_tag(tag)!r}, {writes!r}, (\n{acts}\n    )),")
    init_label = f"Init{_where(model.init_pos)}"
    return "\n".join([
        "{",
        f"  'file': {model.file!r},",
        f"  'variables': {variables!r},",
        f"  'inertial': {tuple(model.inertial)!r},",
        f"  'init_label': {init_label!r},",
        f"  'init': {_conjuncts(model.init, '  ')},",
        "  'assumes': (\n" + "\n".join(assumes) + "\n  ),",
        "  'tags': (\n" + "\n".join(tags) + "\n  ),",
        "}",
    ])


def rules_for(model: Model) -> Rules:
    """``core.Rules`` of ``model``, compiled from ``rules_source`` (the code an export contains)."""
    spec = eval(compile(rules_source(model), f"<rules of {model.file}>", "eval"), {"__builtins__": {}})  # noqa: S307
    return Rules(spec)
