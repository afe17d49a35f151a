"""The frames as spec section 6's table writes them (one ``x' = x`` per action and variable): the
reference ``tests/test_translate_frames.py`` checks the linear translation against."""

from __future__ import annotations

from adlne.expr import Cmp, Const, Formula, Implies, Var, conj, disj
from adlne.model import Model
from adlne.translate_gr1 import action_variable_names, effect_formula, frame_formula


def table_sys_frames(model: Model) -> list[Formula]:
    """Per ``SYS`` action ``act = a -> OR_c (c & FRAME(TAG, c)')``, and the idle frame per tag."""
    act_var = action_variable_names(model)
    out: list[Formula] = []
    for tag in model.sys_tags:
        now = Var(act_var[tag])
        for a in model.actions_of(tag):
            out.append(Implies(Cmp("=", now, Const(a.number)), effect_formula(model, a)))
        out.append(Implies(Cmp("=", now, Const(0)), frame_formula(model, tag, None)))
    return out


def table_fair_outcomes(model: Model) -> list[Formula]:
    """Per ``SYS`` tag and outcome number ``k``: ``OR over fair a of (act = a & c_k & FRAME(TAG, c_k)')``."""
    act_var = action_variable_names(model)
    out: list[Formula] = []
    for tag in model.sys_tags:
        fair = [a for a in model.actions_of(tag) if a.fair]
        for k in range(max((len(a.outcomes) for a in fair), default=0)):
            out.append(disj(*(conj(Cmp("=", Var(act_var[tag]), Const(a.number)), a.outcomes[k].formula,
                                   frame_formula(model, tag, a.outcomes[k]))
                              for a in fair if k < len(a.outcomes))))
    return out
