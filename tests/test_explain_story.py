"""The story of the counter-play (``planners.backends.gr1.story``): shortest first, in the file's terms.

Golden stories: a safety loss forced in the fewest steps (a corridor where the obstacle closes
in), a FOND dead end (a car that may break and cannot be repaired), and a Slugs-style initial
loss. The shortest claim is checked against an explicit attractor computed by the reference
semantics (``adlne.semantics``).
"""

from __future__ import annotations


import pytest

from adlne.expr import Iff, Not, Var
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.load import load_file
from adlne.semantics.game import guarantee_violations, joint_choices, successors
from adlne.semantics.state import initial_states
from planners.backends.gr1 import GR1Backend
from tests.explain_helpers import at_root, run  # noqa: F401 (at_root: a fixture)

pytestmark = pytest.mark.usefixtures("at_root")  # the expected outputs name the files from the root

CASES = "tests/explain_cases"

CORNER = """\
tests/explain_cases/corner.adl: unrealizable; a minimal unrealizable core (5 fixpoint checks, S s)
  tests/explain_cases/corner.adl:10:1  Guarantee: r' != o' & r != o'
      | Guarantee({r' != o', r != o'})
The game restricted to these obligations, with every assumption of the environment kept, is unrealizable; without any one of them it is realizable.
How the environment wins (the shortest play): in 3 step(s) it forces a move that no choice of the system can answer without breaking a guarantee.
  state 1 (initial, Init at line 5): r = 0, o = 3
    the system idles
      - right: the environment wins from there too
      (1 other action is not enabled here)
    then the environment moves: o = 2 (approach, outcome 1 of 2)
  state 2: r = 0, o = 2
    the system idles
      - right: the environment can answer with r = 1, o = 1 (approach, outcome 1 of 2), which breaks the Guarantee at line 10 (r' != o' & r != o')
      (1 other action is not enabled here)
    then the environment moves: o = 1 (approach, outcome 1 of 2)
  state 3: r = 0, o = 1
    the system idles
      - right: the environment can answer with r = 1, o = 0 (approach, outcome 1 of 2), which breaks the Guarantee at line 10 (r' != o' & r != o')
      (1 other action is not enabled here)
    then the environment moves: o = 0 (approach, outcome 1 of 2), which breaks the Guarantee at line 10 (r' != o' & r != o') whatever the system does.
The dilemma: along this play, every choice of the system either lets the environment break the Guarantee at line 10 (r' != o' & r != o') or lets the environment force such a move later.
"""

FOND = """\
tests/explain_cases/fond.adl: unrealizable; a minimal unrealizable core (3 fixpoint checks, S s)
  tests/explain_cases/fond.adl:9:1  Goal: pos = 2
      | Goal({pos = 2})
The game restricted to these obligations, with every assumption of the environment kept, is unrealizable; without any one of them it is realizable.
How the environment wins (the shortest play): it keeps the Goal at line 9 (pos = 2) false for ever.
  state 1 (initial, Init at line 5): pos = 0
    the system idles
      - drive: the environment can answer with broken = 1 (outcome 2 of 2 of drive), from where the Goal at line 9 (pos = 2) can never hold again
    then the environment moves: nothing changes
  and the play is back in state 1: the environment can repeat this for ever, and the Goal at line 9 (pos = 2) never holds.
The dilemma: on this cycle, every choice of the system either lets the environment lead it into a dead end or leaves the Goal at line 9 (pos = 2) out of reach.
"""


def test_a_safety_loss_in_the_fewest_steps():
    code, out, _ = run("explain", f"{CASES}/corner.adl", "--no-checks")
    assert code == 11 and out == CORNER


def forcing_distance(model) -> int:
    """The fewest environment moves that force a broken Guarantee from the initial state (explicit)."""
    from adlne.semantics.game import game_reachable_states
    states = set(game_reachable_states(model)) | set(initial_states(model))
    rank: dict = {}
    k = 0
    while True:
        new = {}
        for s in states:
            if s in rank:
                continue
            # every choice of the system lets the environment break a guarantee now or reach a ranked state
            if all(any(guarantee_violations(model, s, t) or t in rank for t in successors(model, s, c))
                   for c in joint_choices(model, s)):
                new[s] = k
        if not new:
            break
        rank.update(new)
        k += 1
    return min(rank[s] for s in initial_states(model)) + 1


def test_the_safety_play_is_as_short_as_the_explicit_attractor():
    model = load_file(f"{CASES}/corner.adl")
    e = GR1Backend().explain(model)
    play = e.details["play"]
    assert play["kind"] == "safety"
    assert len(play["states"]) == forcing_distance(model) == 3


def test_a_fond_dead_end_is_named():
    code, out, _ = run("explain", f"{CASES}/fond.adl", "--no-checks")
    assert code == 11 and out == FOND


def test_a_slugs_initial_loss_names_the_sys_init_lines_it_breaks():
    spec = GR1Spec((GR1Variable("x"),), (GR1Variable("y"),),
                   sys_init=(Part(Iff(Var("y"), Var("x")), "y follows x"), Part(Not(Var("y")), "y starts low")),
                   name="initial")
    e = GR1Backend().explain(spec)
    assert [o.text for o in e.cores[0]] == ["y <-> x", "!y"]
    assert e.story == ("How the environment wins (the shortest play): the system has no initial choice.",
                       "  initial state: x = 1",
                       "  no choice of the system satisfies SYS_INIT 'y follows x' (y <-> x) and "
                       "SYS_INIT 'y starts low' (!y)")
