"""``GR1Backend.explain``: minimal unrealizable cores and the story of the counter-play, in the file's terms.

The cores come from ``cores`` (QuickXplain, or MARCO for ``--all``), the play from ``story``; the
story is told in the game of the first core together with every action's real precondition
(dropping a precondition that is not in the core would let the story's system do things its
actions cannot), so every choice it shows is one the file allows and every reason it gives is an
element of the core. For an ADLnE model the states show the variables the core reads, the
system's choices are action names, and the environment's moves name the ``ENV`` action and the
outcome that happened.
"""

from __future__ import annotations

import itertools
import time
from typing import Any, Mapping, Sequence

from adlne.expr import current_names, holds, next_names
from adlne.gr1spec import GR1Spec
from adlne.errors import BackendError, TimeLimitExceeded, UnsupportedError
from adlne.limits import Deadline, LimitLike
from adlne.model import Model
from adlne.translate_gr1 import action_variable_names, to_gr1
from planners.base import Explanation, Obligation, Status, parse_options, unsupported_reason
from planners.bdd.manager import Manager

from .cores import CoreSearch, Element, SubGames, find_cores, model_elements, spec_elements
from .story import BREAKS, DEAD_END, LOSES, NOT_ALLOWED, TAKEN, Choice, Play, Teller

MAX_CHOICES = 256       # system choices examined per state of the story
MAX_SHOWN = 6           # of which shown per state


def explain_checked(backend: Any, problem: Model | GR1Spec, options: Mapping[str, Any] | None,
                    deadline: LimitLike, cores: int = 1) -> Explanation:
    """``explain_problem`` behind the option parsing and the capability check, with our errors as statuses."""
    start = time.perf_counter()
    file = problem.file if isinstance(problem, Model) else problem.name
    opts = parse_options(backend, options or {})
    reason = unsupported_reason(backend.capabilities, problem) if isinstance(problem, Model) else None
    if reason is not None and not (isinstance(problem, Model) and not problem.goals):
        return Explanation(Status.UNSUPPORTED, file, details={"reason": reason})
    try:
        return explain_problem(problem, opts, Deadline.of(deadline), cores)
    except UnsupportedError as exc:
        status, why = Status.UNSUPPORTED, str(exc)
    except TimeLimitExceeded as exc:
        status, why = Status.TIMEOUT, str(exc)
    except BackendError as exc:
        status, why = Status.ERROR, str(exc)
    except MemoryError:
        status, why = Status.MEMOUT, "out of memory"
    return Explanation(status, file, seconds=time.perf_counter() - start, details={"reason": why})


def explain_problem(problem: Model | GR1Spec, options: Mapping[str, Any], deadline: Deadline,
                    cores: int = 1) -> Explanation:
    """Cores (up to ``cores``), the story of the first, and what it cost; raises ``TimeLimitExceeded``."""
    start = time.perf_counter()
    model = problem if isinstance(problem, Model) else None
    spec = to_gr1(problem) if isinstance(problem, Model) else problem
    if spec.fair_outcomes:
        raise UnsupportedError(f"{spec.fair_outcomes[0].pos}: explain does not know fair outcomes "
                               "(docs/fair.md); its cores and stories read every outcome as adversarial")
    elements = model_elements(problem, spec) if isinstance(problem, Model) else spec_elements(spec)
    file = problem.file if isinstance(problem, Model) else spec.name
    mgr = Manager(options["bdd"], options["reorder"])
    games = SubGames(spec, elements, mgr, options["order"] == "heuristic")
    search = CoreSearch(games, deadline)
    details: dict[str, Any] = {"elements": len(elements), "bdd": mgr.kind}
    everything = frozenset(range(len(elements)))
    if not search.unrealizable(everything):
        return Explanation(Status.REALIZABLE, file, checks=search.checks, seconds=time.perf_counter() - start,
                           details=details)
    found = find_cores(search, cores)
    details["questions"] = found.answered
    details["core_seconds"] = round(found.seconds, 6)
    out_cores = tuple(tuple(elements[k].obligation for k in c) for c in found.cores)
    story: tuple[str, ...] = ()
    if found.cores:
        first = frozenset(found.cores[0])
        keep = first | {k for k, e in enumerate(elements) if e.obligation.kind == "Precondition"}
        teller = Teller(games, keep, _candidates(spec, games), deadline)
        play = teller.play()
        story = tuple(tell(play, spec, model, elements, frozenset(first)))
        if _choice_count(spec) > MAX_CHOICES:
            story += (f"(the story examines the first {MAX_CHOICES} of the system's {_choice_count(spec)} "
                      "choices at each state)",)
        details["play"] = play_json(play)
    return Explanation(Status.UNREALIZABLE, file, out_cores, True, found.complete, search.checks,
                       time.perf_counter() - start, story, (), details)


def _choice_count(spec: GR1Spec) -> int:
    n = 1
    for v in spec.outputs:
        n *= v.hi - v.lo + 1
    return n


def _candidates(spec: GR1Spec, games: SubGames):
    """The system's choices at a state: every action combination (ADLnE) or output valuation (Slugs)."""
    outputs = spec.outputs
    if spec.action_names:
        ranges = [range(v.lo, v.hi + 1) for v in outputs]
        combos = [dict(zip((v.name for v in outputs), c)) for c in itertools.islice(itertools.product(*ranges),
                                                                                   MAX_CHOICES)]
        return lambda state: combos
    g = games.game
    enc = g.enc
    dom = enc.domains(enc.outputs, False)
    combos = [enc.decode(a, enc.outputs) for a in itertools.islice(g.mgr.pick_iter(dom, enc.cur_outputs),
                                                                  MAX_CHOICES)]
    return lambda state: combos


# ---------------------------------------------------------------------------------------------
# telling


def label(o: Obligation) -> str:
    """``the Guarantee at line 47 (x' != y')``."""
    if o.kind == "Precondition":
        return f"the precondition of {o.name} at line {o.line} ({o.text})"
    if o.kind in ("Goal", "Guarantee"):
        what = o.kind if not o.name else f"{o.kind} of {o.name.split(' (')[0]}"
        return f"the {what} at line {o.line} ({o.text})"
    if o.line <= 0:
        return f"{o.kind} '{o.name}' ({o.text})" if o.name else f"{o.kind} ({o.text})"
    return f"{o.kind} line {o.line} ({o.text})"


def _listing(items: Sequence[str], word: str = "or") -> str:
    items = list(dict.fromkeys(items))
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + f" {word} " + items[-1]


class _Words:
    """How the play's values read in the file's terms."""

    def __init__(self, spec: GR1Spec, model: Model | None, elements: Sequence[Element], core: frozenset[int]):
        self.spec = spec
        self.model = model
        self.elements = elements
        self.core = core
        self.outputs = tuple(v.name for v in spec.outputs)
        self.inputs = tuple(v.name for v in spec.inputs)
        self.tag_of = {}
        if model is not None:
            self.tag_of = {out: tag for tag, out in action_variable_names(model).items()}
        names: set[str] = set()
        for k in core:
            e = elements[k]
            for f in self._formulas(e):
                names |= current_names(f) | next_names(f)
        shown = [n for n in self.inputs if n in names] if model is not None else \
            [n for n in self.inputs + self.outputs if n in names]
        self.shown = tuple(shown) or (self.inputs if model is not None else self.inputs + self.outputs)

    def _formulas(self, e: Element) -> list[Any]:
        s = self.spec
        return ([s.sys_init[k].formula for k in e.sys_init] + [s.sys_trans[k].formula for k in e.sys_trans]
                + [s.sys_liveness[k].formula for k in e.sys_liveness])

    def state(self, values: Mapping[str, int]) -> str:
        return ", ".join(f"{n} = {values[n]}" for n in self.shown)

    def doing(self, outputs: Mapping[str, int]) -> str:
        """``idles`` / ``does step[0][1]`` / ``chooses y = 1``."""
        if self.model is None:
            return "chooses " + (self.choice(outputs) or "(no outputs)")
        name = self.choice(outputs)
        return "idles" if name == "idle" else f"does {name}"

    def choice(self, outputs: Mapping[str, int]) -> str:
        if self.model is None:
            return ", ".join(f"{n} = {outputs[n]}" for n in self.outputs)
        names = [self.spec.action_name(out, outputs[out]) for out in self.outputs if outputs.get(out)]
        return " || ".join(n for n in names if n) or "idle"

    def actions(self, outputs: Mapping[str, int]) -> list[str]:
        if self.model is None:
            return []
        return [n for n in (self.spec.action_name(out, outputs[out]) for out in self.outputs if outputs.get(out)) if n]

    def move(self, before: Mapping[str, int], after: Mapping[str, int]) -> str:
        """The environment's move from ``before`` (with the system's choice) to ``after``."""
        changed = [n for n in self.inputs if before.get(n) != after.get(n)]
        values = ", ".join(f"{n} = {after[n]}" for n in changed) or "nothing changes"
        if self.model is None:
            return values
        causes = _causes(self.model, before, after, self.actions(before))
        return values + (f" ({'; '.join(causes)})" if causes else "")


def _causes(model: Model, s: Mapping[str, int], s2: Mapping[str, int], chosen: Sequence[str]) -> list[str]:
    """Which ENV action (and outcome) and which outcome of the system's action explain ``s -> s2``."""
    out = []
    for tag in model.env_tags:
        for a in model.actions_of(tag):
            if not holds(a.pre, s):
                continue
            hit = [k for k, o in enumerate(a.outcomes, 1) if _outcome_fits(model, a.tag, o, s, s2)]
            if hit:
                out.append(a.name + (f", outcome {hit[0]} of {len(a.outcomes)}" if len(a.outcomes) > 1 else ""))
                break
    for name in chosen:
        a = model.action.get(name)
        if a is None or len(a.outcomes) < 2:
            continue
        hit = [k for k, o in enumerate(a.outcomes, 1) if _outcome_fits(model, a.tag, o, s, s2)]
        if hit:
            out.append(f"outcome {hit[0]} of {len(a.outcomes)} of {name}")
    return out


def _outcome_fits(model: Model, tag: str, o: Any, s: Mapping[str, int], s2: Mapping[str, int]) -> bool:
    try:
        if not holds(o.formula, s, s2):
            return False
    except KeyError:
        return False
    return all(s[v] == s2[v] for v in model.frame(tag, o))


def tell(play: Play, spec: GR1Spec, model: Model | None, elements: Sequence[Element],
         core: frozenset[int]) -> list[str]:
    """The play as lines of text, in the file's terms, ending with the system's dilemma."""
    w = _Words(spec, model, elements, core)
    goal = _goal_label(play, elements, core)
    head = {"initial": "the system has no initial choice",
            "safety": f"in {len(play.states)} step(s) it forces a move that no choice of the system "
                      "can answer without breaking a guarantee",
            "dead end": f"in {len(play.states) - 1} step(s) it forces a state from which {goal} can "
                        "never hold again",
            "liveness": f"it keeps {goal} false for ever"
                        + (" while meeting every Fairness" if spec.env_liveness else "")}[play.kind]
    lines = [f"How the environment wins (the shortest play): {head}."]
    if play.kind == "initial":
        inputs = {n: play.states[0][n] for n in w.inputs}
        lines.append("  initial state: " + ", ".join(f"{n} = {v}" for n, v in inputs.items()))
        lines.append("  no choice of the system satisfies " + _labels(elements, play.final_elements, "and"))
        return lines
    lines += _state_lines(play, w, model, elements, core, goal)
    reasons = _reasons(play, model, elements, core, goal)
    lines += _ending(play, w, model, elements, goal)
    where = "on this cycle" if play.kind == "liveness" else "along this play"
    either = "either " if len(reasons) > 1 else ""
    joined = ", ".join(reasons[:-1]) + ", or " + reasons[-1] if len(reasons) > 2 else " or ".join(reasons)
    lines.append(f"The dilemma: {where}, every choice of the system {either}{joined}.")
    return lines


def _state_lines(play: Play, w: _Words, model: Model | None, elements: Sequence[Element],
                 core: frozenset[int], goal: str) -> list[str]:
    """Each state of the play (a long one shows its first and last states), its choices, the moves."""
    lines: list[str] = []
    shown = _shown_states(len(play.states), play.loop_start)
    for n, (st, choices) in enumerate(zip(play.states, play.choices)):
        if n not in shown:
            if n - 1 in shown:
                skipped = next((k for k in range(n, len(play.states)) if k in shown), len(play.states)) - n
                lines.append(f"  ... {skipped} more state(s) like these ...")
            continue
        mark = ""
        if n == 0:
            where = model.init_pos.line if model is not None else 0
            mark = f" (initial, Init at line {where})" if where > 0 else " (initial)"
        loop = "  <- the cycle starts here" if play.loop_start == n and n else ""
        lines.append(f"  state {n + 1}{mark}: {w.state(st)}{loop}")
        taken = choices[0] if choices else Choice({}, TAKEN)
        lines.append(f"    the system {w.doing(taken.outputs)}")
        lines += _choice_lines(choices[1:], w, st, elements, core, goal)
        if n + 1 < len(play.states) and n + 1 in shown:
            lines.append(f"    then the environment moves: {w.move(_with(st, taken), play.states[n + 1])}")
    return lines


def _reasons(play: Play, model: Model | None, elements: Sequence[Element], core: frozenset[int],
             goal: str) -> list[str]:
    """What every choice of the system meets somewhere on the play (the dilemma's parts)."""
    forbidden: list[int] = []
    broken: list[int] = []
    dead_end = False
    for choices in play.choices:
        for c in choices[1:]:
            inside = tuple(k for k in c.elements if k in core)
            (forbidden if c.verdict == NOT_ALLOWED else broken if c.verdict == BREAKS else []).extend(inside)
            dead_end |= c.verdict == DEAD_END
    reasons = []
    if forbidden:
        reasons.append(("cannot be taken (" + _labels(elements, forbidden, "or") + " is false)") if model is not None
                       else "is not allowed by " + _labels(elements, forbidden, "or"))
    if broken:
        reasons.append("lets the environment break " + _labels(elements, broken, "or"))
    if dead_end and play.kind != "dead end":
        reasons.append("lets the environment lead it into a dead end")
    if play.kind == "safety":
        reasons.append("lets the environment force such a move later")
    elif play.kind == "dead end" or (play.kind == "liveness" and play.loop_start is not None):
        reasons.append(f"leaves {goal} out of reach")
    return reasons


def _ending(play: Play, w: _Words, model: Model | None, elements: Sequence[Element], goal: str) -> list[str]:
    """The last move: the broken guarantee, the dead end, or the way back into the cycle."""
    lines: list[str] = []
    last = play.states[-1]
    taken_last = play.choices[-1][0] if play.choices and play.choices[-1] else Choice({}, TAKEN)
    if play.kind == "safety" and play.final_inputs is not None:
        after = dict(last, **play.final_inputs)
        broken = _labels(elements, play.final_elements, "and")
        if model is not None:
            lines.append(f"    then the environment moves: {w.move(_with(last, taken_last), after)}, which breaks "
                         f"{broken} whatever the system does.")
        else:
            lines.append(f"    then the environment moves: {w.move(_with(last, taken_last), after)}")
            lines.append(f"  and no choice of the system satisfies {broken}.")
    elif play.kind == "dead end":
        lines.append(f"  from state {len(play.states)} on, {goal} can never hold again, whatever anyone does.")
    elif play.kind == "liveness" and play.loop_start is not None:
        back = play.states[play.loop_start]
        lines.append(f"    then the environment moves: {w.move(_with(last, taken_last), back)}")
        lines.append(f"  and the play is back in state {play.loop_start + 1}: the environment can repeat this "
                     f"for ever, and {goal} never holds.")
    if play.truncated:
        lines.append("  (the play is cut short)")
    return lines


SHOWN_STATES = 6    # a longer play shows its first and last states, and its cycle's start


def _shown_states(n: int, loop_start: int | None) -> set[int]:
    if n <= 2 * SHOWN_STATES + 1:
        return set(range(n))
    keep = set(range(SHOWN_STATES)) | set(range(n - SHOWN_STATES, n))
    if loop_start is not None:
        keep.add(loop_start)
    return keep


def _labels(elements: Sequence[Element], which: Sequence[int], word: str) -> str:
    """Readable names of some elements; Slugs lines of one section are grouped."""
    order = list(dict.fromkeys(which))
    groups: dict[str, list[Obligation]] = {}
    out: list[str] = []
    for k in order:
        o = elements[k].obligation
        if o.kind in ("SYS_INIT", "SYS_TRANS", "SYS_LIVENESS") and o.line > 0:
            if o.kind not in groups:
                groups[o.kind] = []
                out.append(o.kind)
            groups[o.kind].append(o)
        else:
            out.append(label(o))
    text = []
    for item in out:
        if item in groups:
            obs = groups[item]
            if len(obs) == 1:
                text.append(label(obs[0]))
            else:
                text.append(f"{item} lines " + _listing([str(o.line) for o in obs], "and"))
        else:
            text.append(item)
    return _listing(text, word)


def _with(state: Mapping[str, int], c: Choice) -> dict[str, int]:
    return dict(state, **c.outputs)


def _goal_label(play: Play, elements: Sequence[Element], core: frozenset[int]) -> str:
    """The goal of the story game that the play defeats (the game lists its goals by source order)."""
    goals = sorted((k for k in core if elements[k].sys_liveness), key=lambda k: elements[k].sys_liveness[0])
    if play.goal is not None and play.goal < len(goals):
        return label(elements[goals[play.goal]].obligation)
    return "every goal" if not goals else "the goal"


def _choice_lines(choices: Sequence[Choice], w: _Words, state: Mapping[str, int], elements: Sequence[Element],
                  core: frozenset[int], goal: str) -> list[str]:
    """One line per other choice, or per kind of choice when there are many."""
    hidden = [c for c in choices if c.verdict == NOT_ALLOWED and not any(k in core for k in c.elements)]
    rest = [c for c in choices if c not in hidden]
    out = []
    if len(rest) <= MAX_SHOWN:
        out += [f"      - {w.choice(c.outputs)}: {_fate(c, w, state, elements, core, goal)}" for c in rest]
    else:
        kinds: dict[str, list[Choice]] = {}
        for c in rest:
            kinds.setdefault(_fate(c, w, state, elements, core, goal, example=False), []).append(c)
        for fate, cs in kinds.items():
            more = f" and {len(cs) - 1} more" if len(cs) > 1 else ""
            out.append(f"      - {w.choice(cs[0].outputs)}{more}: {fate}")
    if hidden:
        one = len(hidden) == 1
        what = ("action is not enabled" if one else "actions are not enabled") if w.model is not None else \
            ("choice is not allowed" if one else "choices are not allowed")
        out.append(f"      ({len(hidden)} other {what} here)")
    return out


def _fate(c: Choice, w: _Words, state: Mapping[str, int], elements: Sequence[Element], core: frozenset[int],
          goal: str, example: bool = True) -> str:
    if c.verdict == NOT_ALLOWED:
        inside = [k for k in c.elements if k in core]
        if w.model is not None:
            return "not enabled here (" + _labels(elements, inside, "and") + " is false)"
        return "not allowed by " + _labels(elements, inside, "and")
    if c.verdict == BREAKS:
        if not example:
            verb = "break" if w.model is not None else "leave nothing that satisfies"
            return f"the environment can then {verb} " + _labels(elements, c.elements, "and")
        answer = " with " + w.move(_with(state, c), dict(state, **(c.reply or {})))
        if w.model is not None:
            return f"the environment can answer{answer}, which breaks " + _labels(elements, c.elements, "and")
        return (f"the environment can answer{answer}, and then nothing satisfies "
                + _labels(elements, c.elements, "and"))
    if c.verdict == DEAD_END:
        if c.reply is not None and example:
            after = dict(state, **c.reply)
            return (f"the environment can answer with {w.move(_with(state, c), after)}, from where {goal} "
                    "can never hold again")
        return f"leads to a state from which {goal} can never hold again"
    if c.verdict == LOSES:
        return "the environment wins from there too"
    return "(leaves this play)"


def play_json(play: Play) -> dict[str, Any]:
    """The play as plain data (``details.play`` of the JSON)."""
    return {"kind": play.kind, "states": [dict(s) for s in play.states], "loop_start": play.loop_start,
            "final_inputs": dict(play.final_inputs) if play.final_inputs is not None else None,
            "final_elements": list(play.final_elements), "goal": play.goal, "truncated": play.truncated,
            "choices": [[{"outputs": dict(c.outputs), "verdict": c.verdict, "elements": list(c.elements),
                          "reply": dict(c.reply) if c.reply is not None else None} for c in cs]
                        for cs in play.choices]}
