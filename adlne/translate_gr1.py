"""Spec section 6: a loaded ``Model`` to the GR(1) specification ``GR1Spec`` (thesis section 3.2).

Every model variable is an input (the environment moves the world); each ``SYS`` tag with
actions owns one output ``act_TAG`` in ``0..n``. The parts follow the table of spec section 6,
with the settled points of section 8 and docs/architecture.md readings 1-4 and 7:

- ENV_INIT: ``Init``.
- SYS_INIT: ``act = a -> PRE*(a)`` over the initial state (settled point 1).
- SYS_TRANS: ``act' = a -> PRE*(a)'`` (law 4) and every ``Guarantee`` (law-3 ``SYS`` tags too).
- ENV_TRANS: ``act = a -> OR_c (c & FRAME(TAG, c)')`` (laws 2 and 5), ``act = 0 ->
  FRAME(TAG, none)'`` (idle), for every ``ENV`` tag ``OR_a (PRE(a) & OR_c (c & FRAME(TAG, c)'))``
  (settled point 2: no action variable), ``x' = x`` for every inertial ``var``, every ``Assume``.
- SYS_LIVENESS: every ``Goal``; ENV_LIVENESS: every ``Fairness``.
- fair outcomes (docs/fair.md, not a Slugs part): for each ``SYS`` tag and outcome number
  ``k``, ``OR over fair actions a of (act = a & c_k(a) & FRAME(TAG, c_k)')``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .expr import Cmp, Const, Formula, Implies, Var, conj, disj, prime
from .gr1spec import GR1Spec, GR1Variable, Part

if TYPE_CHECKING:
    from .model import Action, Model, Outcome

ACTION_PREFIX = "act_"


def action_variable_names(model: Model) -> dict[str, str]:
    """For each ``SYS`` tag with actions, the name of its action variable (``act_SYS_1``)."""
    taken = {v.name for v in model.variables}
    out: dict[str, str] = {}
    for tag in model.sys_tags:
        name = ACTION_PREFIX + tag
        while name in taken:  # a model variable already has this name: keep both distinct
            name += "_"
        taken.add(name)
        out[tag] = name
    return out


def frame_formula(model: Model, tag: str, outcome: Outcome | None,
                  shared: dict[str, Formula] | None = None) -> Formula:
    """``FRAME(TAG, c)'``: every state variable of ``tag`` that ``c`` does not write keeps its value.

    ``shared``: one ``x' = x`` node per variable for all the frames of a translation, so that
    readers that remember nodes (the BDD encoding) build each once, not once per action (the
    vault at N = 100: 41,000 such nodes in 205 frames)."""
    keep = model.frame(tag, outcome)
    if shared is None:
        shared = {}
    return conj(*(shared.get(v.name) or shared.setdefault(v.name, _unchanged(v.name))
                  for v in model.variables if v.name in keep))


def effect_formula(model: Model, action: Action, shared: dict[str, Formula] | None = None) -> Formula:
    """``OR over outcomes c of (c & FRAME(TAG, c)')`` for one action (``shared``: as ``frame_formula``)."""
    return disj(*(conj(o.formula, frame_formula(model, action.tag, o, shared)) for o in action.outcomes))


def to_gr1(model: Model) -> GR1Spec:
    """The GR(1) game of spec section 6 for a loaded model."""
    act_var = action_variable_names(model)
    inputs = tuple(GR1Variable(v.name, v.lo, v.hi, v.is_bool) for v in model.variables)
    outputs: list[GR1Variable] = []
    names: list[tuple[str, tuple[tuple[int, str], ...]]] = []
    sys_init: list[Part] = []
    sys_trans: list[Part] = []
    env_trans: list[Part] = []
    shared: dict[str, Formula] = {}              # the frames' ``x' = x`` nodes, one per variable

    for tag in model.sys_tags:
        acts = model.actions_of(tag)
        assert [a.number for a in acts] == list(range(1, len(acts) + 1)), f"{tag} is numbered 1..n"
        out = act_var[tag]
        outputs.append(GR1Variable(out, 0, len(acts), is_bool=False))
        names.append((out, tuple((a.number, a.name) for a in acts)))
        now, nxt = Var(out), Var(out, primed=True)
        for a in acts:
            chosen = Cmp("=", now, Const(a.number))
            sys_init.append(Part(
                Implies(chosen, a.pre_star),
                f"settled point 1: {out} = {a.number} -> PRE*({a.name})", a.pos))
            sys_trans.append(Part(
                Implies(Cmp("=", nxt, Const(a.number)), prime(a.pre_star)),  # type: ignore[arg-type]
                f"law 4: {out}' = {a.number} -> PRE*({a.name})'", a.pos))
            env_trans.append(Part(
                Implies(chosen, effect_formula(model, a, shared)),
                f"laws 2 and 5: {out} = {a.number} -> EFF({a.name}) & FRAME({tag})'", a.pos))
        env_trans.append(Part(
            Implies(Cmp("=", now, Const(0)), frame_formula(model, tag, None, shared)),
            f"idle: {out} = 0 -> FRAME({tag}, none)'", acts[0].pos))

    fair_outcomes = fair_outcome_parts(model, act_var)
    for c in model.guarantees:
        sys_trans.append(Part(c.formula, c.origin or "Guarantee", c.pos))

    for tag in model.env_tags:
        acts = model.actions_of(tag)
        body = disj(*(conj(a.pre, effect_formula(model, a, shared)) for a in acts))
        listed = ", ".join(a.name for a in acts)
        env_trans.append(Part(
            body, f"ENV tag {tag}: OR over {listed} of PRE & EFF & FRAME({tag})'", acts[0].pos))

    for name in model.inertial:
        env_trans.append(Part(_unchanged(name), f"inertia: {name}' = {name}", model.var[name].pos))
    for c in model.assumptions:
        env_trans.append(Part(c.formula, c.origin or "Assume", c.pos))

    return GR1Spec(
        inputs=inputs,
        outputs=tuple(outputs),
        env_init=(Part(model.init, "Init", model.init_pos),),
        sys_init=tuple(sys_init),
        env_trans=tuple(env_trans),
        sys_trans=tuple(sys_trans),
        env_liveness=tuple(Part(f.formula, "Fairness", f.pos) for f in model.fairness),
        sys_liveness=tuple(Part(g.formula, "Goal", g.pos) for g in model.goals),
        name=model.domain,
        action_names=tuple(names),
        fair_outcomes=fair_outcomes,
    )


def fair_outcome_parts(model: Model, act_var: dict[str, str]) -> tuple[Part, ...]:
    """Per ``SYS`` tag and outcome number ``k``: the moves in which a fair action takes outcome ``k``."""
    parts: list[Part] = []
    for tag in model.sys_tags:
        fair = [a for a in model.actions_of(tag) if a.fair]
        for k in range(max((len(a.outcomes) for a in fair), default=0)):
            with_k = [a for a in fair if k < len(a.outcomes)]
            body = disj(*(conj(Cmp("=", Var(act_var[tag]), Const(a.number)), a.outcomes[k].formula,
                               frame_formula(model, tag, a.outcomes[k])) for a in with_k))
            listed = ", ".join(a.name for a in with_k)
            parts.append(Part(body, f"fair outcome {k + 1} of {listed}", with_k[0].pos))
    return tuple(parts)


def _unchanged(name: str) -> Formula:
    return Cmp("=", Var(name, primed=True), Var(name))
