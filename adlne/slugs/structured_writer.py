"""Writer of a ``GR1Spec`` as ``.structuredslugs`` text that Slugs' own compiler accepts.

Slugs' ``tools/StructuredSlugsParser/compiler.py`` (with ``Parser.py``) reads one formula per
line. Its arithmetic is ``+`` between natural numbers only (``-`` and ``*`` raise, ``^`` is
parsed but not translated), comparisons ``= != < <= > >=`` between sums, Booleans are never
numbers (``b = 1`` is a syntax error), names are ``[A-Za-z_][A-Za-z0-9_]*`` without the
keywords ``X F G U W next TRUE FALSE``, negative numerals do not exist, and ``->``/``<->``
group to the left. So each formula is rewritten into that subset: every comparison is made
linear and split as ``sum of positive terms + c1 OP sum of positive terms + c2`` (a constant
factor ``k * x`` becomes ``x + ... + x``), comparisons that read Booleans are expanded over
their values (``b = 1`` is ``b``, ``b' = b`` is ``b' <-> b``), negations are pushed into
comparisons, exclusive or becomes ``!(a <-> b)``, and every operand of ``->``/``<->`` that is
not atomic is parenthesised. Names that Slugs cannot read (``at_cabinet[3]``) get a Slugs name
(``at_cabinet_3``), an integer with a negative lower bound is stored shifted to ``0..hi-lo``,
and ``#@`` comments (which Slugs ignores) record both, so our reader restores the original.
"""

from __future__ import annotations

import itertools
import re

from ..errors import UnsupportedError
from ..expr import (FALSE, TRUE, And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies,
                    IntExpr, Node, Not, Or, Var, children, conj, disj, fold)
from ..gr1spec import GR1Spec, GR1Variable, Part

SLUGS_KEYWORDS = frozenset({"X", "F", "G", "U", "W", "next", "TRUE", "FALSE",
                            "LEASTSIGNIFICANTBITOVERWRITES"})
_SLUGS_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NEGATE = {"=": "!=", "!=": "=", "<": ">=", ">=": "<", ">": "<=", "<=": ">"}
_DECIDE = {"=": lambda v: v == 0, "!=": lambda v: v != 0, "<": lambda v: v < 0,
           "<=": lambda v: v <= 0, ">": lambda v: v > 0, ">=": lambda v: v >= 0}
SECTION_ORDER = (("ENV_INIT", "env_init"), ("SYS_INIT", "sys_init"), ("ENV_TRANS", "env_trans"),
                 ("SYS_TRANS", "sys_trans"), ("ENV_LIVENESS", "env_liveness"),
                 ("SYS_LIVENESS", "sys_liveness"))
MAX_BOOL_SPLIT = 8  # a comparison reading more Booleans than this is refused (2**8 cases)


def slugs_names(spec: GR1Spec) -> dict[str, str]:
    """For every variable, the name it has in the Slugs file (legal names stay as they are)."""
    def legal(name: str) -> bool:
        return bool(_SLUGS_NAME.fullmatch(name)) and name not in SLUGS_KEYWORDS

    out = {v.name: v.name for v in spec.variables if legal(v.name)}
    taken = set(out)
    for v in spec.variables:
        if v.name in out:
            continue
        base = re.sub(r"[^A-Za-z0-9_]", "_", v.name.replace("-", "m").replace("]", ""))
        name = base if base and not base[0].isdigit() else "v_" + base
        while name in taken or not legal(name):
            name += "_"
        taken.add(name)
        out[v.name] = name
    return out


class _Rewriter:
    """Rewrites formulas of one specification into the subset Slugs' compiler translates."""

    def __init__(self, spec: GR1Spec):
        self.vars = {v.name: v for v in spec.variables}
        self.names = slugs_names(spec)
        self.offset = {v.name: v.lo for v in spec.variables if not v.is_bool and v.lo < 0}

    # --- formulas -------------------------------------------------------------------------
    def formula(self, f: Formula) -> Formula:
        """``f`` in the subset Slugs' compiler translates: bottom-up with a stack of its own (any
        depth), a comparison taken whole (``cmp``)."""
        done: dict[int, Formula] = {}      # rewritten nodes by id: ``!!x`` needs its grandchild's

        def step(n: Node, args: list[Formula]) -> Formula:
            out = self._step(n, args, done)
            done[id(n)] = out
            return out

        return fold(f, step, _formula_kids)  # type: ignore[arg-type]

    def _step(self, f: Node, args: list[Formula], done: dict[int, Formula]) -> Formula:
        """One node rewritten, its sub-formulas already rewritten (``args``; ``done`` by id)."""
        if isinstance(f, BoolConst):
            return f
        if isinstance(f, Var):
            if self.vars[f.name].is_bool:
                return Var(self.names[f.name], f.primed)
            return self.cmp(Cmp("!=", f, Const(0)))
        if isinstance(f, Cmp):
            return self.cmp(f)
        if isinstance(f, Not):
            return self.negate(f.arg, args[0], done)
        if isinstance(f, And):
            return conj(*args)
        if isinstance(f, Or):
            return disj(*args)
        if isinstance(f, Implies):
            left, right = args
            if left == FALSE or right == TRUE:
                return TRUE
            return right if left == TRUE else Implies(left, right)
        if isinstance(f, Iff):
            return Iff(args[0], args[1])
        raise TypeError(f"not a formula: {f!r}")

    def negate(self, f: Formula, rewritten: Formula, done: dict[int, Formula]) -> Formula:
        """``!f`` rewritten, from ``f`` rewritten: into a comparison, or a double negation dropped."""
        if isinstance(f, Cmp):
            return self.cmp(Cmp(_NEGATE[f.op], f.left, f.right))
        if isinstance(f, Not):
            return done[id(f.arg)]
        if isinstance(rewritten, BoolConst):
            return BoolConst(not rewritten.value)
        return Not(rewritten)

    # --- comparisons ----------------------------------------------------------------------
    def cmp(self, c: Cmp) -> Formula:
        bools = sorted({(v.name, v.primed) for v in _vars(c) if self.vars[v.name].is_bool})
        if not bools:
            return self.linear(c)
        if c.op in ("=", "!=") and isinstance(c.left, Var) and isinstance(c.right, Var) \
                and all(self.vars[v.name].is_bool for v in (c.left, c.right)):
            same = Iff(self.formula(c.left), self.formula(c.right))
            return same if c.op == "=" else Not(same)
        if len(bools) > MAX_BOOL_SPLIT:
            raise UnsupportedError(f"a comparison reads {len(bools)} Boolean variables; Slugs "
                                   "cannot compare Booleans as numbers and expanding it is too big")
        cases = []
        for values in itertools.product((0, 1), repeat=len(bools)):
            fixed = dict(zip(bools, values))
            body = self.linear(_substitute(c, fixed))  # type: ignore[arg-type]
            lits = [Var(self.names[n], p) if val else Not(Var(self.names[n], p))
                    for (n, p), val in fixed.items()]
            cases.append(conj(*lits, body))
        return disj(*cases)

    def linear(self, c: Cmp) -> Formula:
        terms: dict[tuple[str, bool], int] = {}
        const = self.lin(c.left, 1, terms) + self.lin(c.right, -1, terms)
        for (name, _primed), k in terms.items():
            const += k * self.offset.get(name, 0)  # x = x_file + lo for shifted domains
        terms = {key: k for key, k in terms.items() if k}
        if not terms:
            return TRUE if _DECIDE[c.op](const) else FALSE
        left = [(key, k) for key, k in terms.items() if k > 0]
        right = [(key, -k) for key, k in terms.items() if k < 0]
        return Cmp(c.op, self.sum(left, max(const, 0)), self.sum(right, max(-const, 0)))

    def lin(self, e: IntExpr, scale: int, terms: dict[tuple[str, bool], int]) -> int:
        """Add ``scale * e`` to ``terms``; return its constant part."""
        if isinstance(e, Const):
            return scale * e.value
        if isinstance(e, BoolConst):
            return scale * int(e.value)
        if isinstance(e, Var):
            key = (e.name, e.primed)
            terms[key] = terms.get(key, 0) + scale
            return 0
        if isinstance(e, Arith):
            if e.op == "+":
                return self.lin(e.left, scale, terms) + self.lin(e.right, scale, terms)
            if e.op == "-":
                return self.lin(e.left, scale, terms) + self.lin(e.right, -scale, terms)
            if e.op == "*":
                for factor, other in ((e.left, e.right), (e.right, e.left)):
                    sub: dict[tuple[str, bool], int] = {}
                    k = self.lin(factor, 1, sub)
                    if not any(sub.values()):
                        return self.lin(other, scale * k, terms)
                raise UnsupportedError("a product of two variable expressions cannot be written for Slugs")
        raise TypeError(f"not an integer expression: {e!r}")

    def sum(self, terms: list[tuple[tuple[str, bool], int]], const: int) -> IntExpr:
        atoms: list[IntExpr] = [Var(self.names[name], primed)
                                for (name, primed), k in terms for _ in range(k)]
        if const or not atoms:
            atoms.append(Const(const))
        out = atoms[0]
        for a in atoms[1:]:
            out = Arith("+", out, a)
        return out


def _vars(node: Node) -> list[Var]:
    if isinstance(node, Var):
        return [node]
    if isinstance(node, (Arith, Cmp)):
        return _vars(node.left) + _vars(node.right)
    return []


def _substitute(node: Node, fixed: dict[tuple[str, bool], int]) -> Node:
    if isinstance(node, Var):
        key = (node.name, node.primed)
        return Const(fixed[key]) if key in fixed else node
    if isinstance(node, Arith):
        return Arith(node.op, _substitute(node.left, fixed), _substitute(node.right, fixed))  # type: ignore[arg-type]
    if isinstance(node, Cmp):
        return Cmp(node.op, _substitute(node.left, fixed), _substitute(node.right, fixed))  # type: ignore[arg-type]
    return node


# --- printing -------------------------------------------------------------------------------
def slugs_text(f: Formula) -> str:
    """Infix text of a rewritten formula, parenthesised for Slugs' precedence and grouping (any depth)."""
    def step(n: Node, args: list[str]) -> str:
        if isinstance(n, BoolConst):
            return "TRUE" if n.value else "FALSE"
        if isinstance(n, Var):
            return n.name + ("'" if n.primed else "")
        if isinstance(n, Cmp):
            return f"{_int_text(n.left)} {n.op} {_int_text(n.right)}"
        if isinstance(n, Not):
            return "!" + (args[0] if isinstance(n.arg, (Var, BoolConst, Not)) else f"({args[0]})")
        if isinstance(n, And):
            return " & ".join(_wrap(a, t, (Or, Implies, Iff)) for a, t in zip(n.args, args))
        if isinstance(n, Or):
            return " | ".join(_wrap(a, t, (And, Implies, Iff)) for a, t in zip(n.args, args))
        if isinstance(n, (Implies, Iff)):
            sym = " -> " if isinstance(n, Implies) else " <-> "
            return _wrap(n.left, args[0]) + sym + _wrap(n.right, args[1])
        raise TypeError(f"not a formula: {n!r}")

    return fold(f, step, _formula_kids)


def _formula_kids(n: Node) -> tuple[Node, ...]:
    """The sub-formulas of ``n``: a comparison is written whole, its integer sides are not formulas."""
    return () if isinstance(n, Cmp) else children(n)


def _is_atom(f: Formula) -> bool:
    return isinstance(f, (BoolConst, Var, Cmp, Not))


def _wrap(f: Formula, text: str, kinds: tuple[type, ...] | None = None) -> str:
    """``text`` (of operand ``f``): parenthesised when ``f`` is of one of ``kinds`` (default: when not atomic)."""
    needs = not _is_atom(f) if kinds is None else isinstance(f, kinds)
    return f"({text})" if needs else text


def _int_text(e: IntExpr) -> str:
    """A rewritten sum's text: a chain ``((a + b) + c) ...`` read along its left spine (any length)."""
    atoms: list[IntExpr] = []
    while isinstance(e, Arith):
        assert e.op == "+", "rewritten sums hold only '+'"
        atoms.append(e.right)
        e = e.left
    atoms.append(e)
    return " + ".join(_int_text(a) if isinstance(a, Arith) else
                      str(a.value) if isinstance(a, Const) else a.name + ("'" if a.primed else "")
                      for a in reversed(atoms))


def _declaration(v: GR1Variable, name: str) -> str:
    if v.is_bool:
        return name
    lo = 0 if v.lo < 0 else v.lo
    return f"{name}:{lo}...{v.hi - v.lo + lo}"


def _comment(text: str) -> str:
    return "# " + " ".join(text.split())


def to_structuredslugs(spec: GR1Spec) -> str:
    """The ``.structuredslugs`` text of ``spec``, with each part's origin as a comment."""
    if spec.fair_outcomes:
        first = spec.fair_outcomes[0]
        raise UnsupportedError(f"{first.pos}: fair outcomes ({first.origin}) are strong fairness, "
                               "which a GR(1) file cannot state (its assumptions are justice []<> "
                               "only); solve with --backend gr1 instead (docs/fair.md)")
    rw = _Rewriter(spec)
    names = rw.names
    out: list[str] = [f"# GR(1) specification {spec.name or '(unnamed)'}, written by adlne",
                      "# Turn model as in Slugs: the environment moves first, then the system."]
    if spec.name and re.fullmatch(r"\S+", spec.name):
        out.append(f"#@spec {spec.name}")
    for ours, theirs in names.items():
        if ours != theirs:
            out.append(f"#@name {theirs} {ours}")
    for name, lo in rw.offset.items():
        out.append(f"#@offset {names[name]} {lo}")
    for output, table in spec.action_names:
        for number, action in table:
            out.append(f"#@action {names.get(output, output)} {number} {action}")
    # Comments go here, before the first section: Slugs' compiler reads a comment line inside
    # [INPUT]/[OUTPUT] as a variable name.
    for output, table in spec.action_names:
        if table:
            out.append(_comment(f"{names.get(output, output)}: 0 = idle, "
                                + ", ".join(f"{k} = {n}" for k, n in table)))
    for name, lo in rw.offset.items():
        hi = spec.variable(name).hi
        out.append(_comment(f"{name} in {lo}..{hi} is stored as {names[name]} = {name} - ({lo})"))
    for title, vs in (("INPUT", spec.inputs), ("OUTPUT", spec.outputs)):
        out += ["", f"[{title}]"]
        out.extend(_declaration(v, names[v.name]) for v in vs)
    for title, attr in SECTION_ORDER:
        out += ["", f"[{title}]"]
        part: Part
        for part in getattr(spec, attr):
            if part.origin:
                out.append(_comment(part.origin))
            out.append(_part_text(rw, part))
    return "\n".join(out) + "\n"


def _part_text(rw: _Rewriter, part: Part) -> str:
    """The Slugs line of one part. Formulas are rewritten and printed with a stack of their own
    (any depth); the arithmetic inside a comparison (``lin``) recurses, so a sum nested past
    Python's recursion (thousands of terms in one chain) is refused at its line."""
    try:
        return slugs_text(rw.formula(part.formula))
    except RecursionError:
        depth = fold(part.formula, lambda n, args: 1 + max(args, default=0))
        raise UnsupportedError(f"{part.pos}: a formula ({part.origin}) whose arithmetic is nested {depth} "
                               "levels deep, deeper than the Slugs writer recurses (Python's recursion "
                               "limit)") from None
