"""Small controllers and fast bulk work in gr1: minimised machines (judged by the reference semantics),
the bulk automaton, BDD minterms, the time limit inside every loop, option messages, start-up."""

from __future__ import annotations

import random
import subprocess
import sys
import time

import pytest

from adlne.errors import OptionError
from adlne.limits import Deadline
from adlne.load import load_file
from adlne.translate_gr1 import to_gr1
from planners.base import Status, solve
from planners.backends.gr1 import GR1Backend, build_automaton
from planners.backends.gr1.minimize import MealyMachine, mealy_machine, minimize
from planners.bdd import Manager
from tests.helpers import EXAMPLES, ExpiresIn
from tests.mealy_check import choice_of, machine_wins

GAMES = ["tgrid.adl", "vault.adl", "switching/case1.adl", "dynamic_navigation.adl"]


@pytest.mark.parametrize("example", GAMES)
def test_minimised_machine_still_wins_by_the_reference_semantics(example):
    model = load_file(EXAMPLES / example)
    strategy = GR1Backend().synthesize(model)
    aut = build_automaton(strategy)
    machine = strategy.minimal_machine(aut)
    assert 1 <= machine.states <= len(aut.nodes)
    assert machine_wins(model, machine, choice_of(strategy)) is None
    full = mealy_machine(aut, machine.inputs, machine.outputs, machine.outputs)
    assert machine_wins(model, full, choice_of(strategy)) is None      # the unminimised one too


@pytest.mark.parametrize("n", [10, 20])
def test_minimised_bigger_vault_machine_wins_by_the_reference_semantics(n):
    model = load_file(EXAMPLES / "vault.adl", {"N": n})
    strategy = GR1Backend().synthesize(model)
    machine = strategy.minimal_machine(build_automaton(strategy))
    assert machine.states == 1
    assert machine_wins(model, machine, choice_of(strategy)) is None


def test_the_judge_refuses_a_machine_that_loses():
    model = load_file(EXAMPLES / "vault.adl")
    strategy = GR1Backend().synthesize(model)
    good = strategy.minimal_machine()
    idle = MealyMachine(good.inputs, good.outputs, 0,
                        ((tuple((x, (0,) * len(y), 0) for x, y, _ in good.transitions[0])),))
    why = machine_wins(model, idle, choice_of(strategy))
    assert why is not None and "avoids Goal 1" in why          # idling for ever never docks surveyed
    broken = MealyMachine(good.inputs, good.outputs, good.start, good.transitions[:1] + ((),) * (len(good.transitions) - 1))
    assert "no move" in machine_wins(model, broken, choice_of(strategy))


def test_minimisation_is_a_bisimulation_quotient():
    # two copies of a 2-state toggle, entered on different inputs: the quotient has the 2 states
    t = ((0,), (1,))
    rows = (
        (((0,), t[0], 1), ((1,), t[0], 3)),        # start
        (((0,), t[1], 2),), (((0,), t[0], 1),),    # copy A: outputs 1, 0, 1, ...
        (((0,), t[1], 4),), (((0,), t[0], 3),),    # copy B
    )
    small = minimize(MealyMachine(("x",), ("y",), 0, rows))
    assert small.states == 2
    assert small.step(0, {"x": 1}) == ({"y": 0}, 1) and small.step(1, {"x": 0})[0] == {"y": 1}


def test_minimize_option_reports_and_exports_the_machine(tmp_path):
    out = tmp_path / "m.json"
    r = solve(GR1Backend(), load_file(EXAMPLES / "switching" / "case1.adl"),
              {"minimize": "true", "strategy_json": str(out)})
    assert r.status is Status.REALIZABLE
    assert 1 <= r.details["minimized_states"] < r.details["strategy_states"]
    import json
    data = json.loads(out.read_text())["mealy"]
    assert len(data["states"]) == r.details["minimized_states"] + 1 and data["start"] == 0


def _reference_successors(strategy, node_bits, goal, cur_order, nxt_order):
    """One cofactor per state, as the automaton was once built: the judge of the bulk enumeration."""
    mgr = strategy.game.mgr
    here = {b: bool(v) for b, v in zip(cur_order, node_bits)}
    out = []
    for k, rel in enumerate(strategy.steps[goal]):
        for a in mgr.pick_iter(mgr.cofactor(rel, here), strategy.game.enc.next_bits):
            out.append((tuple(int(a[b]) for b in nxt_order), k))
    return sorted(out)


@pytest.mark.parametrize("bulk", [False, True])
@pytest.mark.parametrize("example", ["tgrid.adl", "switching/case1.adl"])
def test_bulk_automaton_equals_per_state_cofactors(example, bulk, monkeypatch):
    import planners.backends.gr1.export as export
    from planners.backends.gr1.strategy import slugs_state_order
    if bulk:
        monkeypatch.setattr(export, "BULK_STATES", 0)        # the numpy walk and numbering
    strategy = GR1Backend().synthesize(load_file(EXAMPLES / example))
    aut = build_automaton(strategy)
    assert isinstance(aut.nodes, export.NodeColumns) == bulk
    g = strategy.game
    cur, nxt = slugs_state_order(g), slugs_state_order(g, primed=True)
    assert len(aut.nodes) == strategy.size()
    for node in aut.nodes:
        got = sorted((aut.nodes[s].bits, aut.nodes[s].goal) for s in node.successors)
        assert got == _reference_successors(strategy, node.bits, node.goal, cur, nxt)


@pytest.mark.parametrize("example", ["tgrid.adl", "switching/case1.adl"])
def test_the_reachable_states_are_searched_and_counted_once_per_strategy(example, monkeypatch):
    fresh = build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / example)))
    strategy = GR1Backend().synthesize(load_file(EXAMPLES / example))   # its size counted them
    images = []
    game = type(strategy.game)
    prime, count = game.prime, game.state_count                         # the search's image step, the count
    monkeypatch.setattr(game, "prime", lambda g, u: images.append(u) or prime(g, u))
    monkeypatch.setattr(game, "state_count", lambda g, u: images.append(u) or count(g, u))
    reached = strategy.reachable()
    assert build_automaton(strategy) == fresh and images == []          # the same automaton, no image
    assert strategy.reachable() == reached and strategy.size() == len(fresh.nodes) and images == []


@pytest.mark.parametrize("example", ["tgrid.adl", "switching/case1.adl", "dynamic_navigation.adl"])
def test_numpy_numbering_is_the_queue_numbering(example, monkeypatch):
    import planners.backends.gr1.export as export
    strategy = GR1Backend().synthesize(load_file(EXAMPLES / example))
    monkeypatch.setattr(export, "BULK_STATES", 0)            # numpy even for small automata
    bulk = build_automaton(strategy)
    monkeypatch.setattr(export, "BULK_BITS", 0)              # the queue over Python integers
    assert build_automaton(strategy) == bulk and len(bulk.nodes) > 5


def test_the_json_text_is_the_slugs_shape_one_node_per_line():
    import json
    from planners.backends.gr1.export import Automaton, slugs_json_text, to_slugs_json
    aut = build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / "switching/case1.adl")))
    text = slugs_json_text(aut)
    assert json.loads(text) == to_slugs_json(aut) and text.count("\n") == len(aut.nodes) + 2
    empty = Automaton(aut.variables, (), 0)
    assert json.loads(slugs_json_text(empty)) == to_slugs_json(empty)


def test_the_json_of_a_columns_automaton_is_the_json_of_its_nodes(monkeypatch):
    import json

    import planners.backends.gr1.export as export
    monkeypatch.setattr(export, "BULK_STATES", 0)            # the numpy path and its columns
    aut = build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / "switching/case1.adl")))
    assert isinstance(aut.nodes, export.NodeColumns)
    as_nodes = export.Automaton(aut.variables, tuple(aut.nodes), aut.initial)
    text = export.slugs_json_text(aut)
    assert text == export.slugs_json_text(as_nodes) and json.loads(text) == export.to_slugs_json(as_nodes)
    assert aut.nodes[-1] == as_nodes.nodes[-1] and aut.nodes[1:3] == as_nodes.nodes[1:3]


def _random_dnf(mgr, names, rnd, terms: int, fewest_literals: int):
    """A random disjunction of up to ``terms`` cubes of ``fewest_literals``..6 literals over ``names``."""
    u = mgr.false
    for _ in range(rnd.randint(0, terms)):
        c = mgr.true
        for n in rnd.sample(names, rnd.randint(fewest_literals, 6)):
            c &= mgr.var(n) if rnd.random() < 0.5 else ~mgr.var(n)
        u |= c
    return u


def _fourteen_bits(kind: str, seed: int):
    """A manager with 14 declared bits, their names and a seeded random source."""
    mgr = Manager(kind)
    names = [f"v{i}" for i in range(14)]
    mgr.declare(names)
    return mgr, names, random.Random(seed)


def _care_cut(names, rnd):
    """The care set in a random order and a random point to split it at."""
    care = rnd.sample(names, len(names))
    return care, rnd.randint(0, len(care))


@pytest.mark.parametrize("kind", ["cudd", "autoref"])
def test_minterm_arrays_are_the_minterms_split_into_parts(kind):
    mgr, names, rnd = _fourteen_bits(kind, 7)
    for _ in range(150):
        u = _random_dnf(mgr, names, rnd, terms=6, fewest_literals=1)
        care, cut = _care_cut(names, rnd)
        high, low = mgr.minterm_arrays(u, (care[:cut], care[cut:]))
        joined = sorted(h << (len(care) - cut) | w for h, w in zip(high.tolist(), low.tolist()))
        assert joined == sorted(mgr.minterms(u, care))
    with pytest.raises(ValueError, match="more than 62 bits"):
        mgr.minterm_arrays(mgr.true, ([f"w{i}" for i in range(63)],))


def _random_cases(kind: str, seed: int, trials: int, terms: int, most: int):
    """Per trial: the manager, its 14 names, the random source, 1 to ``most`` random diagrams (some complemented, FALSE and TRUE on
    some trials), and a random care set split at a random cut."""
    mgr, names, rnd = _fourteen_bits(kind, seed)
    for trial in range(trials):
        roots = [_random_dnf(mgr, names, rnd, terms=terms, fewest_literals=1) for _ in range(rnd.randint(1, most))]
        roots = [~u if rnd.random() < 0.3 else u for u in roots] + [mgr.false, mgr.true][: trial % 3]
        care, cut = _care_cut(names, rnd)
        yield trial, mgr, names, rnd, roots, care, cut


@pytest.mark.parametrize("kind", ["cudd", "autoref"])
def test_minterm_rows_of_many_roots_are_each_roots_minterms(kind):
    for trial, mgr, _, _, roots, care, cut in _random_cases(kind, 11, 60, terms=6, most=5):
        tag, high, low = mgr.minterm_rows(roots, (care[:cut], care[cut:]))
        for i, u in enumerate(roots):
            sel = tag == i
            joined = sorted(h << (len(care) - cut) | w for h, w in zip(high[sel].tolist(), low[sel].tolist()))
            assert joined == sorted(mgr.minterms(u, care)), (trial, i)
    wide = [f"w{i}" for i in range(40)]                 # 80 bits in two parts: minterm_arrays per root
    primed = [w + "'" for w in wide]
    mgr.declare(wide + primed)
    u = mgr.cube({**{w: True for w in wide}, **{w: False for w in primed if w != "w39'"}})
    tag, a, b = mgr.minterm_rows([mgr.false, u], (wide, primed))
    assert sorted(zip(a.tolist(), b.tolist())) == [((1 << 40) - 1, 0), ((1 << 40) - 1, 1)]
    assert tag.tolist() == [1, 1]
    with pytest.raises(ValueError, match="outside the care set"):
        mgr.minterm_rows([mgr.var("v0")], (["v1"],))


def _packed_rows(rows, low_bits: int):
    """``minterm_rows``'s rows (root index, high part, low part) as sorted integers, to compare."""
    import numpy as np
    tag, high, low = rows
    return np.sort((tag << 32) | (high << low_bits) | low)


@pytest.mark.parametrize("kind", ["cudd", "autoref"])
def test_joined_minterm_rows_are_minterm_rows_at_any_cut(kind):
    for trial, mgr, names, rnd, roots, care, cut in _random_cases(kind, 13, 40, terms=8, most=4):
        parts = (care[:cut], care[cut:])
        want = _packed_rows(mgr.minterm_rows(roots, parts), len(care) - cut)
        levels = [None, 0, len(care), rnd.randint(0, len(care)), rnd.randint(0, len(care))]
        for level in levels:                                      # None: the level of least estimated work
            got = _packed_rows(mgr.joined_minterm_rows(roots, parts, cut=level), len(care) - cut)
            assert got.tolist() == want.tolist(), (trial, level)
    assert [len(a) for a in mgr.joined_minterm_rows([mgr.false], (names,))] == [0, 0]
    with pytest.raises(ValueError, match="outside the care set"):
        mgr.joined_minterm_rows([mgr.var("v0")], (["v1"],))


@pytest.mark.parametrize("example", ["tgrid.adl", "switching/case1.adl", "switching/case7.adl"])
def test_the_joined_walk_builds_the_automaton_of_the_full_walk(example, monkeypatch):
    import planners.backends.gr1.export as export
    from planners.bdd.manager import Manager
    monkeypatch.setattr(export, "BULK_STATES", 0)            # the numpy path, whatever the size
    joined = build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / example)))
    monkeypatch.setattr(export, "DENSE_BITS", 0)             # targets by np.searchsorted, not a table
    assert build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / example))) == joined
    monkeypatch.setattr(export, "BULK_BITS", 0)              # the queue over Python integers
    assert build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / example))) == joined
    monkeypatch.setattr(export, "BULK_BITS", 62)
    monkeypatch.setattr(export, "PACKED_BITS", 0)            # rows and sorted keys, as for pairs over 62 bits
    monkeypatch.setattr(Manager, "joined_minterm_keys", lambda *a: pytest.fail("packed keys used"))
    assert build_automaton(GR1Backend().synthesize(load_file(EXAMPLES / example))) == joined


@pytest.mark.parametrize("kind", ["cudd", "autoref"])
def test_minterms_are_the_satisfying_assignments(kind):
    mgr = Manager(kind)
    names = [f"v{i}" for i in range(9)]
    mgr.declare(names)
    rnd = random.Random(5)
    for _ in range(200):
        u = _random_dnf(mgr, names, rnd, terms=5, fewest_literals=0)
        u = ~u if rnd.random() < 0.3 else u
        care = rnd.sample(names, len(names))
        expected = sorted(int("".join("1" if a[b] else "0" for b in care), 2) for a in mgr.pick_iter(u, care))
        assert sorted(mgr.minterms(u, care)) == expected
    with pytest.raises(ValueError, match="outside the care set"):
        mgr.minterms(mgr.var("v0"), ["v1"])


def test_time_limit_holds_inside_the_fixpoint_and_reports_progress():
    seen = []
    model = load_file(EXAMPLES / "vault.adl", {"N": 40})
    deadline = Deadline(3.0, observer=lambda phase, done, total: seen.append(phase))
    r = solve(GR1Backend(), model, {"reorder": "off", "world": "false"}, deadline)
    assert r.status is Status.TIMEOUT and deadline.elapsed() < 3.0 + 1.0
    assert "gr1 encoding" in seen and "gr1 fixpoint (Y iterations)" in seen


def test_time_limit_holds_inside_the_world_fixpoint():
    """The world form's fixpoint checks the limit (a limit passing there, whatever the machine's
    speed: a 4 s limit on the vault at N = 100 stopped being reached once the round made it faster)."""
    model = load_file(EXAMPLES / "vault.adl", {"N": 20})
    deadline = ExpiresIn("gr1 fixpoint")
    r = solve(GR1Backend(), model, {}, deadline)
    assert r.status is Status.TIMEOUT and "gr1 world form (determinism)" in deadline.phases
    assert deadline.phases[-1].startswith("gr1 fixpoint") and deadline.phases[-1] in r.details["reason"]


def test_time_limit_holds_while_encoding_a_big_game():
    spec = to_gr1(load_file(EXAMPLES / "vault.adl", {"N": 100}))
    start = time.perf_counter()
    r = GR1Backend().solve_spec(spec, deadline=0.3)
    assert r.status is Status.TIMEOUT and time.perf_counter() - start < 0.3 + 1.0


@pytest.mark.parametrize("option,words", [
    ("reorder=sometimes", "expected one of off, warmup, on"),
    ("bdd=sylvan", "expected one of cudd, autoref"),
    ("order=random", "expected one of heuristic, declaration"),
    ("max_strategy_states=many", "expected a non-negative integer, got 'many'"),
    ("minimize=perhaps", "expected a Boolean"),
])
def test_every_option_value_is_checked_by_name(option, words):
    key, value = option.split("=")
    with pytest.raises(OptionError, match=words):
        solve(GR1Backend(), load_file(EXAMPLES / "vault.adl"), {key: value})


def test_the_bdd_manager_does_not_load_networkx_until_dd_needs_it():
    code = ("import sys; from planners.bdd import Manager; Manager('cudd'); "
            "print('networkx.classes' in sys.modules); "
            "import dd.bdd, dd._utils; b = dd.bdd.BDD(); b.declare('x', 'y'); "
            "g = dd.bdd.to_nx(b, [b.add_expr('x & y')]); "
            "print(type(g).__name__, g.number_of_nodes(), 'networkx.classes' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "MultiDiGraph", "3", "True"]


def test_structured_slugs_parser_tables_are_cached(tmp_path):
    code = ("from adlne.slugs.structured_reader import _parser, _cache_file; _parser(); print(_cache_file())")
    env = {**__import__("os").environ, "PLANNERS_CACHE": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    cache = tmp_path / "structuredslugs-lalr.lark-cache"
    assert out.stdout.strip() == str(cache) and cache.stat().st_size > 1000


def test_a_slugsin_file_is_read_without_importing_lark(tmp_path):
    spec = tmp_path / "tiny.slugsin"
    spec.write_text("[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\n| ! a' b'\n", encoding="utf-8")
    code = (f"import sys; from adlne.slugs import read_slugs_file; s = read_slugs_file({str(spec)!r}); "
            "print(len(s.sys_trans), 'lark' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["1", "False"]


@pytest.mark.parametrize("width", [8, 40])
def test_compacted_edges_are_sorted_indices_with_or_without_sinks(width):
    import numpy as np

    from planners.backends.gr1.export import _compact_edges
    src = np.array([5, 3, 5, 9, 3], dtype=np.int64)
    dst = np.array([3, 5, 9, 5, 3], dtype=np.int64)
    keys, start, d_idx = _compact_edges(src, dst, np.array([3], dtype=np.int64), width)
    assert keys.tolist() == [3, 5, 9] and start.tolist() == [0, 2, 4, 5]     # node c's edges: start[c]:start[c+1]
    s_idx = np.repeat(np.arange(len(keys)), np.diff(start))
    assert list(zip(s_idx.tolist(), d_idx.tolist())) == [(0, 0), (0, 1), (1, 0), (1, 2), (2, 1)]
    sink = np.array([3, 5, 5, 3], dtype=np.int64), np.array([5, 3, 7, 3], dtype=np.int64)   # 7: no edge out
    keys, start, d_idx = _compact_edges(*sink, np.array([2], dtype=np.int64), width)      # 2: an initial sink
    assert keys.tolist() == [2, 3, 5, 7] and start.tolist() == [0, 0, 2, 4, 4]
    s_idx = np.repeat(np.arange(len(keys)), np.diff(start))
    assert list(zip(s_idx.tolist(), d_idx.tolist())) == [(1, 1), (1, 2), (2, 1), (2, 3)]
    packed = (src << width) | dst if 2 * width <= 62 else None                # the packed pairs, as the walk gives them
    if packed is not None:
        keys, start, d_idx = _compact_edges(None, None, np.array([3], dtype=np.int64), width, packed)
        assert keys.tolist() == [3, 5, 9] and start.tolist() == [0, 2, 4, 5] and d_idx.tolist() == [0, 1, 0, 2, 1]
