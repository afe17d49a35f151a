"""A ``Model`` as ADLnE text (``planners convert ... --to adl``) that ``adlne.load`` reads back.

Grounded names ``x[3]`` and ``x[1][2]`` are declared as arrays when their indices fill a box;
every action is written grounded (no ``s.t.``). Effects are written with the left-side rule of
spec section 5 (``{on_a_b, !clear_a, n = 3}``) when that reads back to the same formula, and
literally with primes otherwise; guarantees and assumptions are written literally.
"""

from __future__ import annotations

import re
from itertools import product

from ..errors import UnsupportedError
from ..expr import TRUE, And, Cmp, Const, Formula, Var, to_text, unprime, var_refs, walk
from ..model import Action, Model, Variable, VarKind

_ELEMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[-?[0-9]+\])+)$")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
WIDTH = 96


def model_to_adl(model: Model, header: str = "") -> str:
    """The ADLnE source of ``model``; ``header`` lines are written first as comments."""
    out: list[str] = [f"# {line}".rstrip() for line in header.splitlines()]
    out.append(f"domain {model.domain}")
    for name, value in model.constants:
        out.append(f"const {name} = {value}")
    out.append("")
    out.extend(_declarations(model.variables))
    for ag in model.agents:
        out.append(f"agent {ag.name} = ({ag.x}, {ag.y})")
    out.append("")
    if model.init != TRUE:
        out.append(_wrap("Init(", _items(model.init), ")"))
        out.append("")
    for a in model.actions:
        out.append(_action(a))
        out.append("")
    for g in model.guarantees:
        out.append(f"Guarantee({{{to_text(g.formula)}}})")
    for g in model.assumptions:
        out.append(f"Assume({{{to_text(g.formula)}}})")
    for p in model.penalties:
        out.append(f"Penalty({p.weight}, {{{to_text(p.formula)}}})")
    for f in model.fairness:
        out.append(f"Fairness({{{to_text(f.formula)}}})")
    for g in model.goals:
        out.append(_wrap("Goal(", _items(g.formula), ")"))
    return "\n".join(out).rstrip() + "\n"


def _declarations(variables: tuple[Variable, ...]) -> list[str]:
    """``var``/``input`` lines; array elements grouped into one declaration per array."""
    lines: list[str] = []
    arrays: dict[str, list[tuple[tuple[int, ...], Variable]]] = {}
    order: list[tuple[str, str]] = []
    for v in variables:
        m = _ELEMENT.match(v.name)
        if m:
            base = m.group(1)
            idx = tuple(int(x) for x in re.findall(r"-?[0-9]+", m.group(2)))
            if base not in arrays:
                arrays[base] = []
                order.append(("array", base))
            arrays[base].append((idx, v))
        elif _IDENT.match(v.name):
            order.append(("scalar", v.name))
        else:
            raise UnsupportedError(f"variable name {v.name!r} cannot be written in ADLnE")
    by_name = {v.name: v for v in variables}
    for kind, name in order:
        if kind == "scalar":
            v = by_name[name]
            lines.append(f"{_kind(v)} {v.name}: {v.type_text()}")
            continue
        elems = arrays[name]
        dims = len(elems[0][0])
        types = {(e.type_text(), e.kind) for _, e in elems}
        ranges = [range(min(i[d] for i, _ in elems), max(i[d] for i, _ in elems) + 1) for d in range(dims)]
        box = set(product(*ranges))
        if any(len(i) != dims for i, _ in elems) or len(types) != 1 or box != {i for i, _ in elems}:
            raise UnsupportedError(f"the elements of {name}[...] do not form one array of one type")
        v = elems[0][1]
        shape = "".join(f"[{r.start}..{r.stop - 1}]" for r in ranges)
        lines.append(f"{_kind(v)} {name}{shape}: {v.type_text()}")
    return lines


def _kind(v: Variable) -> str:
    return "input" if v.kind is VarKind.INPUT else "var"


def _action(a: Action) -> str:
    pre = "TRUE" if a.pre == TRUE else ", ".join("{" + ", ".join(_items(c.formula)) + "}" for c in a.precondition)
    outcomes = ["{" + ", ".join(_effect_items(o.formula)) + "}" for o in a.outcomes]
    eff = ", ".join(outcomes)
    if len(eff) + 11 > WIDTH:   # one outcome per line
        eff = (",\n" + " " * 11).join(outcomes)
    lines = [f"Action({a.name}, {a.tag},", f"  PRECOND: {pre}", f"  EFFECT:  {'fair ' if a.fair else ''}{eff}"]
    if a.cost != Const(1):
        lines.append(f"  COST: {to_text(a.cost)}")
    return "\n".join(lines) + ")"


def _items(f: Formula) -> list[str]:
    """The comma-separated items of a clause: the top-level conjuncts."""
    parts = f.args if isinstance(f, And) else (f,)
    return [to_text(p) for p in parts] or ["TRUE"]


def _effect_items(f: Formula) -> list[str]:
    """Outcome items by the left-side rule when that is faithful, else literal (with primes)."""
    if _leftside_faithful(f):
        return _items(unprime(f))  # type: ignore[arg-type]
    return [to_text(f)]


def _leftside_faithful(f: Formula) -> bool:
    """True when reading ``unprime(f)`` by the left-side rule gives back ``f``."""
    inside_cmp: set[int] = set()
    for node in walk(f):
        if isinstance(node, Cmp):
            if any(not v.primed for v in var_refs(node.left)) or any(v.primed for v in var_refs(node.right)):
                return False
            inside_cmp.update(id(n) for n in walk(node))
    return all(node.primed for node in walk(f) if isinstance(node, Var) and id(node) not in inside_cmp)


def _wrap(head: str, items: list[str], tail: str) -> str:
    """``head{a, b, ...}tail`` broken into lines of at most ``WIDTH`` characters."""
    text = head + "{" + ", ".join(items) + "}" + tail
    if len(text) <= WIDTH:
        return text
    lines, cur = [], head + "{"
    for i, item in enumerate(items):
        piece = item + ("," if i < len(items) - 1 else "}" + tail)
        if len(cur) + len(piece) + 1 > WIDTH and cur.strip() not in (head + "{").strip():
            lines.append(cur.rstrip())
            cur = "  "
        cur += piece + " "
    lines.append(cur.rstrip())
    return "\n".join(lines)
