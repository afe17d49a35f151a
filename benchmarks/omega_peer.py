"""The ``omega`` peer: a ``GR1Spec`` solved by omega's GR(1) synthesizer (``omega.games.gr1``).

omega (Filippidis, https://github.com/tulip-control/omega) solves the same fixpoint (Bloem,
Jobstmann, Piterman, Pnueli and Sa'ar, "Synthesis of Reactive(1) Designs", JCSS 78(3), 2012)
on its own BDD encoding of integer variables. The specification is written in omega's TLA+
syntax with the turn model of ``adlne.gr1spec``: Mealy (``aut.moore = False``), the system's
action binding only after moves the environment may make (``aut.plus_one = False``: a
guarantee over the next inputs must not fail on moves the environment cannot make), and
realizability "for every initial environment state some initial system state wins"
(``aut.qinit = '\\A \\E'``). Each variable's domain is added to its
player's initial condition and action, as the explicit-state reading keeps every value in its
domain. An environment liveness ``[]<>A`` is omega's persistence ``<>[]~A``.
"""

from __future__ import annotations

import contextlib
import io
import re
import time
from typing import Any

from adlne.expr import (And, Arith, BoolConst, Cmp, Const, Formula, Iff, Implies, IntExpr, Not, Or,
                        Var, has_prime)
from adlne.gr1spec import GR1Spec, GR1Variable, Part

_OPS = {"=": "=", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}


class OmegaUnsupported(Exception):
    """A specification this translation cannot give omega (liveness over primed variables)."""


class _Writer:
    """adlne formulas as omega expressions, with names made legal and unique."""

    def __init__(self, spec: GR1Spec):
        self.names: dict[str, str] = {}
        self.bools: set[str] = set()
        for i, v in enumerate(spec.variables):
            self.names[v.name] = f"{re.sub(r'[^A-Za-z0-9_]', '_', v.name)}_{i}"
            if v.is_bool:
                self.bools.add(v.name)

    def var(self, v: Var) -> str:
        return self.names[v.name] + ("'" if v.primed else "")

    def formula(self, f: Formula) -> str:
        if isinstance(f, BoolConst):
            return "TRUE" if f.value else "FALSE"
        if isinstance(f, Var):
            if f.name in self.bools:
                return self.var(f)
            return f"({self.var(f)} != 0)"
        if isinstance(f, Not):
            return f"(~ {self.formula(f.arg)})"
        if isinstance(f, (And, Or)):
            if not f.args:
                return "TRUE" if isinstance(f, And) else "FALSE"
            sep = r" /\ " if isinstance(f, And) else r" \/ "
            return "(" + sep.join(self.formula(a) for a in f.args) + ")"
        if isinstance(f, Implies):
            return f"({self.formula(f.left)} => {self.formula(f.right)})"
        if isinstance(f, Iff):
            return f"({self.formula(f.left)} <=> {self.formula(f.right)})"
        if isinstance(f, Cmp):
            return self.cmp(f)
        raise TypeError(f"not a formula: {f!r}")

    def cmp(self, c: Cmp) -> str:
        left, right = c.left, c.right
        for a, b in ((left, right), (right, left)):  # a Boolean against 0/1 is a literal
            if isinstance(a, Var) and a.name in self.bools and isinstance(b, Const) and c.op in ("=", "!="):
                if b.value not in (0, 1):
                    return "FALSE" if c.op == "=" else "TRUE"
                positive = (b.value == 1) == (c.op == "=")
                return self.var(a) if positive else f"(~ {self.var(a)})"
        if all(isinstance(e, Var) and e.name in self.bools for e in (left, right)) and c.op in ("=", "!="):
            text = f"({self.var(left)} <=> {self.var(right)})"  # type: ignore[arg-type]
            return text if c.op == "=" else f"(~ {text})"
        return f"({self.int(left)} {_OPS[c.op]} {self.int(right)})"

    def int(self, e: IntExpr) -> str:
        if isinstance(e, Const):
            return str(e.value) if e.value >= 0 else f"(0 - {-e.value})"
        if isinstance(e, BoolConst):
            return "1" if e.value else "0"
        if isinstance(e, Var):
            if e.name in self.bools:
                return f"(ite({self.var(e)}, 1, 0))"
            return self.var(e)
        if isinstance(e, Arith):
            return f"({self.int(e.left)} {e.op} {self.int(e.right)})"
        raise TypeError(f"not an integer expression: {e!r}")

    def domain(self, v: GR1Variable, primed: bool) -> str:
        name = self.names[v.name] + ("'" if primed else "")
        return "TRUE" if v.is_bool else rf"(({v.lo} <= {name}) /\ ({name} <= {v.hi}))"

    def conj(self, parts: tuple[Part, ...], extra: list[str]) -> str:
        items = [self.formula(p.formula) for p in parts] + extra
        return r" /\ ".join(items) if items else "TRUE"


def automaton(spec: GR1Spec) -> Any:
    """The omega ``temporal.Automaton`` of ``spec`` (built, not yet solved)."""
    from omega.symbolic import temporal as trl

    for p in spec.sys_liveness + spec.env_liveness:
        if has_prime(p.formula):
            raise OmegaUnsupported(f"liveness over the next state ({p.origin}) is not a state predicate")
    w = _Writer(spec)
    aut = trl.Automaton()
    decl = {w.names[v.name]: ("bool" if v.is_bool else (v.lo, v.hi)) for v in spec.variables}
    aut.declare_variables(**decl)
    aut.varlist["env"] = [w.names[v.name] for v in spec.inputs]
    aut.varlist["sys"] = [w.names[v.name] for v in spec.outputs]
    aut.prime_varlists()
    aut.moore = False
    aut.plus_one = False
    aut.qinit = r"\A \E"
    aut.init["env"] = w.conj(spec.env_init, [w.domain(v, False) for v in spec.inputs])
    aut.init["sys"] = w.conj(spec.sys_init, [w.domain(v, False) for v in spec.outputs])
    aut.action["env"] = w.conj(spec.env_trans, [w.domain(v, True) for v in spec.inputs])
    aut.action["sys"] = w.conj(spec.sys_trans, [w.domain(v, True) for v in spec.outputs])
    goals = [w.formula(p.formula) for p in spec.sys_liveness] or ["TRUE"]
    persist = [f"~ {w.formula(p.formula)}" for p in spec.env_liveness] or ["FALSE"]
    aut.win["[]<>"] = aut.bdds_from(*goals)
    aut.win["<>[]"] = aut.bdds_from(*persist)
    return aut


def solve_omega(spec: GR1Spec, transducer: bool = True) -> dict[str, Any]:
    """Realizability by omega, and (when realizable and ``transducer``) its strategy; with timings."""
    from omega.games import gr1

    t0 = time.perf_counter()
    aut = automaton(spec)
    t1 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):  # omega prints its verdicts
        z, yij, xijk = gr1.solve_streett_game(aut)
        realizable = gr1.is_realizable(z, aut)
        t2 = time.perf_counter()
        if realizable and transducer:
            gr1.make_streett_transducer(z, yij, xijk, aut)
    t3 = time.perf_counter()
    return {"status": "realizable" if realizable else "unrealizable",
            "details": {"seconds": {"encode": t1 - t0, "fixpoint": t2 - t1, "strategy": t3 - t2},
                        "bdd_nodes": len(aut.bdd)}}
