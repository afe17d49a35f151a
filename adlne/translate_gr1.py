r"""Spec section 6: a loaded ``Model`` to the GR(1) specification ``GR1Spec`` (thesis section 3.2).

Every model variable is an input (the environment moves the world); each ``SYS`` tag with
actions owns one output ``act_TAG`` in ``0..n``. The parts follow the table of spec section 6,
with the settled points of section 8 and docs/architecture.md readings 1-4 and 7:

- ENV_INIT: ``Init``.
- SYS_INIT: ``act = a -> PRE*(a)`` over the initial state (settled point 1).
- SYS_TRANS: ``act' = a -> PRE*(a)'`` (law 4) and every ``Guarantee`` (law-3 ``SYS`` tags too).
- ENV_TRANS: for a ``SYS`` tag, the laws 2 and 5 ``act = a -> OR_c (c & FRAME(TAG, c)')`` and the
  idle ``act = 0 -> FRAME(TAG, none)'``, written linearly (below); for every ``ENV`` tag
  ``OR_a (PRE(a) & OR_c (c & FRAME(TAG, c)'))`` (settled point 2: no action variable), ``x' = x``
  for every inertial ``var``, every ``Assume``.
- SYS_LIVENESS: every ``Goal``; ENV_LIVENESS: every ``Fairness``.
- fair outcomes (docs/fair.md, not a Slugs part): for each ``SYS`` tag and outcome number
  ``k``, ``OR over fair actions a of (act = a & c_k(a) & FRAME(TAG, c_k)')``.

The frames of a ``SYS`` tag, linear in the input. Written as the table says, they are one
``v' = v`` conjunct per action and per variable of the tag the action leaves alone (actions x
variables: 49 million at grid 50). With ``W(a)`` what some outcome of ``a`` writes (idle
writes nothing) and ``TW`` what the tag writes, ``FRAME(TAG, c) = (W(a) \ W(c)) + (TW \ W(a))``
for an outcome ``c`` of ``a``, and the second set does not depend on ``c``. So the laws are:

- per action: ``act = a -> OR_c (c & FRAME_a(c)')``, ``FRAME_a(c)``: ``W(a) \ W(c)`` keeps its
  value (the local frame: empty for an action with one outcome);
- per variable ``v`` of ``TW`` (origin ``law 2: frame of v``): ``v' = v | act = w_1 | ... | act =
  w_m`` over the actions ``w_i`` that write ``v`` (the explanatory frame axiom; idle is never one).

Equivalent: at ``act = a`` the variable parts say exactly ``TW \ W(a)`` keeps its value, a
conjunct common to every outcome, so it distributes into ``OR_c`` and gives the table's part;
at ``act = 0`` they say ``TW`` keeps its value, the idle part (which is left out: it would be
``act = 0 -> TRUE``). The ENV_TRANS of a tag is the same conjunction over every value ``0..n``
of its action variable (values outside the domain never occur: SYS_TRANS and SYS_INIT keep the
outputs in it). Its size is the sum of the write sets, not actions x variables.
``tests/test_translate_frames.py`` checks the BDDs against the table's form.

An ``ENV`` tag has no action variable to name the action taken, so its parts keep the
per-action frames of the table. A fair outcome part is ``OR_a (act = a & c_k(a) &
FRAME_a(c_k)')`` conjoined with the tag's variable parts (the same nodes): exactly the table's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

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


def frame_formula(model: Model, tag: str, outcome: Outcome | None, frames: Frames | None = None) -> Formula:
    """``FRAME(TAG, c)'`` as the table of spec section 6 writes it: every state variable of ``tag``
    that ``c`` does not write keeps its value (``frames``: the translation's shared nodes)."""
    return (frames or Frames(model)).keep(model.frame(tag, outcome))


def effect_formula(model: Model, action: Action, frames: Frames | None = None) -> Formula:
    """``OR over outcomes c of (c & FRAME(TAG, c)')`` for one action, as the table writes it
    (an ``ENV`` tag's actions, which have no action variable for the linear frames)."""
    frames = frames or Frames(model)
    return disj(*(conj(o.formula, frame_formula(model, action.tag, o, frames)) for o in action.outcomes))


def to_gr1(model: Model) -> GR1Spec:
    """The GR(1) game of spec section 6 for a loaded model."""
    act_var = action_variable_names(model)
    inputs = tuple(GR1Variable(v.name, v.lo, v.hi, v.is_bool) for v in model.variables)
    outputs: list[GR1Variable] = []
    names: list[tuple[str, tuple[tuple[int, str], ...]]] = []
    sys_init: list[Part] = []
    sys_trans: list[Part] = []
    env_trans: list[Part] = []
    frames = Frames(model)

    for tag in model.sys_tags:
        acts = model.actions_of(tag)
        assert [a.number for a in acts] == list(range(1, len(acts) + 1)), f"{tag} is numbered 1..n"
        out = act_var[tag]
        outputs.append(GR1Variable(out, 0, len(acts), is_bool=False))
        names.append((out, tuple((a.number, a.name) for a in acts)))
        nxt = Var(out, primed=True)
        for a in acts:
            chosen = frames.chosen(out, a)
            sys_init.append(Part(
                Implies(chosen, a.pre_star),
                f"settled point 1: {out} = {a.number} -> PRE*({a.name})", a.pos))
            sys_trans.append(Part(
                Implies(Cmp("=", nxt, Const(a.number)), prime(a.pre_star)),  # type: ignore[arg-type]
                f"law 4: {out}' = {a.number} -> PRE*({a.name})'", a.pos))
            env_trans.append(Part(
                Implies(chosen, frames.local_effect(a)),
                f"laws 2 and 5: {out} = {a.number} -> EFF({a.name}) & FRAME({tag})' on W({a.name})", a.pos))
        env_trans.extend(frames.variable_parts(tag, out))

    fair_outcomes = fair_outcome_parts(model, act_var, frames)
    for c in model.guarantees:
        sys_trans.append(Part(c.formula, c.origin or "Guarantee", c.pos))

    for tag in model.env_tags:
        acts = model.actions_of(tag)
        body = disj(*(conj(a.pre, effect_formula(model, a, frames)) for a in acts))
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


class Frames:
    """The linear frames of one translation (module docstring), every node built once.

    ``unchanged``: one ``v' = v`` node per variable (so that readers that remember nodes, the BDD
    encoding, build each once); ``chosen``: one ``act = a`` node per action; the variable parts of
    a tag once (ENV_TRANS and the fair outcomes share them)."""

    def __init__(self, model: Model):
        self.model = model
        self.unchanged: dict[str, Formula] = {}
        self._chosen: dict[tuple[str, int], Formula] = {}
        self._parts: dict[str, tuple[Part, ...]] = {}
        self._index = {v.name: k for k, v in enumerate(model.variables)}
        from .model import VarKind      # here, not at the top: a Slugs solve imports this module, not the model's classes
        self._state = frozenset(v.name for v in model.variables if v.kind is VarKind.STATE)

    def keep(self, names: Iterable[str]) -> Formula:
        """``v' = v`` for each state variable of ``names``, in declaration order."""
        kept = sorted((v for v in names if v in self._state), key=self._index.__getitem__)
        return conj(*(self.unchanged.get(v) or self.unchanged.setdefault(v, _unchanged(v)) for v in kept))

    def chosen(self, out: str, a: Action) -> Formula:
        """``act = a`` (one node per action)."""
        key = (out, a.number)
        node = self._chosen.get(key)
        if node is None:
            node = self._chosen[key] = Cmp("=", Var(out), Const(a.number))
        return node

    def local_effect(self, a: Action) -> Formula:
        """``OR over outcomes c of (c & FRAME_a(c)')``: ``W(a) \\ W(c)`` keeps its value."""
        written = a.writes
        return disj(*(conj(o.formula, self.keep(written - o.writes)) for o in a.outcomes))

    def variable_parts(self, tag: str, out: str) -> tuple[Part, ...]:
        """Per state variable ``v`` the tag writes: ``v' = v | act = w`` over its writers ``w``."""
        if tag not in self._parts:
            model = self.model
            writers: dict[str, list[Formula]] = {}
            for a in model.actions_of(tag):
                for v in a.writes:
                    writers.setdefault(v, []).append(self.chosen(out, a))
            parts = []
            for v in sorted(writers, key=self._index.__getitem__):
                if v in self._state:
                    parts.append(Part(disj(self.keep((v,)), *writers[v]), f"law 2: frame of {v}",
                                      model.var[v].pos))
            self._parts[tag] = tuple(parts)
        return self._parts[tag]


def fair_outcome_parts(model: Model, act_var: dict[str, str], frames: Frames | None = None) -> tuple[Part, ...]:
    """Per ``SYS`` tag and outcome number ``k``: the moves in which a fair action takes outcome ``k``.

    ``OR over a of (act = a & c_k(a) & FRAME_a(c_k)')`` and the tag's variable frames (module docstring)."""
    frames = frames or Frames(model)
    parts: list[Part] = []
    for tag in model.sys_tags:
        fair = [a for a in model.actions_of(tag) if a.fair]
        if not fair:
            continue
        out = act_var[tag]
        kept = [p.formula for p in frames.variable_parts(tag, out)]
        for k in range(max(len(a.outcomes) for a in fair)):
            with_k = [a for a in fair if k < len(a.outcomes)]
            moves = disj(*(conj(frames.chosen(out, a), a.outcomes[k].formula,
                                frames.keep(a.writes - a.outcomes[k].writes)) for a in with_k))
            listed = ", ".join(a.name for a in with_k)
            parts.append(Part(conj(moves, *kept), f"fair outcome {k + 1} of {listed}", with_k[0].pos))
    return tuple(parts)


def _unchanged(name: str) -> Formula:
    return Cmp("=", Var(name, primed=True), Var(name))
