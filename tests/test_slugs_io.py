"""Slugs interoperability: the ``.structuredslugs`` writer and reader, the ``.slugsin`` reader."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from adlne.errors import LoadError, UnsupportedError
from adlne.expr import (FALSE, TRUE, And, Arith, Cmp, Const, Iff, Implies, Not, Or, Var,
                        flatten_chains, holds, var_refs, walk)
from adlne.gr1spec import GR1Spec, GR1Variable, Part
from adlne.load import load_file
from adlne.slugs import (SLUGSIN, STRUCTURED, detect_format, read_slugs_file, read_slugs_text,
                         read_slugsin_text, read_structuredslugs_text, slugs_names, to_structuredslugs)
from adlne.slugs.z3_equivalence_check import equivalent, spec_differences
from adlne.slugs.structured_writer import slugs_text
from adlne.translate_gr1 import to_gr1
from tests.helpers import EXAMPLES, SHARED, ExpiresAfter, requires_shared

SLUGS_DIR = SHARED / "benchmarks" / "external" / "slugs"


def roundtrip(spec: GR1Spec) -> GR1Spec:
    return read_structuredslugs_text(to_structuredslugs(spec), "out.structuredslugs")


def all_valuations(names: list[str]):
    for values in itertools.product((0, 1), repeat=len(names)):
        yield dict(zip(names, values))


# --- export then import ------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["vault", "tgrid", "switching", "dynamic_navigation"])
def test_export_then_import_is_the_same_specification(name: str) -> None:
    spec = to_gr1(load_file(EXAMPLES / f"{name}.adl"))
    back = roundtrip(spec)
    assert [(v.name, v.lo, v.hi, v.is_bool) for v in back.variables] == \
        [(v.name, v.lo, v.hi, v.is_bool) for v in spec.variables]
    for part in ("env_init", "sys_init", "env_trans", "sys_trans", "env_liveness", "sys_liveness"):
        assert len(getattr(back, part)) == len(getattr(spec, part))
        assert [p.origin for p in getattr(back, part)] == [p.origin for p in getattr(spec, part)]
    assert spec_differences(spec, back) == []
    assert back.action_names == spec.action_names and back.name == spec.name


def test_vault_export_reads_like_the_thesis() -> None:
    text = to_structuredslugs(to_gr1(load_file(EXAMPLES / "vault.adl")))
    lines = text.splitlines()
    inputs = lines[lines.index("[INPUT]") + 1: lines.index("[OUTPUT]") - 1]
    assert inputs[:4] == ["docked", "battery_low", "at_dockingArea", "at_cabinet_1"]
    assert "#@name at_cabinet_1 at_cabinet[1]" in lines and "#@action act_SYS 13 dock" in lines
    assert "act_SYS:0...14" in lines
    assert "# law 4: act_SYS' = 13 -> PRE*(dock)'" in lines
    assert lines[lines.index("# law 4: act_SYS' = 13 -> PRE*(dock)'") + 1] == \
        "act_SYS' = 13 -> (!docked' & at_dockingArea')"
    assert "docked & surveyed_1 & surveyed_2 & surveyed_3 & surveyed_4 & surveyed_5" in lines
    # no comment inside [INPUT]/[OUTPUT]: Slugs' compiler would read it as a variable name
    body = lines[lines.index("[INPUT]"): lines.index("[ENV_INIT]")]
    assert not any(line.startswith("#") for line in body)


def test_switching_export_uses_only_what_slugs_compiles() -> None:
    text = to_structuredslugs(to_gr1(load_file(EXAMPLES / "switching.adl")))
    formulas = [ln for ln in text.splitlines() if ln and not ln.startswith(("#", "["))]
    assert not any(op in ln for ln in formulas for op in (" - ", "*", "^"))
    assert "act_SYS_1 = 3 -> (a_y' + 1 = a_y & a_x' = a_x)" in formulas
    assert "battery' >= 8" in formulas
    assert "a_x:0...11" in formulas and "act_SYS_1:0...12" in formulas


# --- the writer's rewriting --------------------------------------------------------------------
def _spec(*variables: GR1Variable) -> GR1Spec:
    return GR1Spec(inputs=variables, outputs=())


def _write_one(formula, *variables: GR1Variable) -> str:
    spec = GR1Spec(inputs=variables, outputs=(), sys_trans=(Part(formula),))
    lines = to_structuredslugs(spec).splitlines()
    return lines[lines.index("[SYS_TRANS]") + 1]


X = GR1Variable("x", 0, 11, False)
Y = GR1Variable("y", 0, 11, False)
B = GR1Variable("b")
C = GR1Variable("c")


@pytest.mark.parametrize("formula, text", [
    (Cmp("=", Var("x", True), Arith("-", Var("x"), Const(3))), "x' + 3 = x"),
    (Cmp(">=", Arith("*", Const(2), Var("x", True)), Arith("+", Var("y"), Const(1))), "x' + x' >= y + 1"),
    (Cmp("<", Arith("-", Var("x"), Var("y")), Const(-2)), "x + 2 < y"),
    (Cmp("=", Var("x"), Var("x")), "TRUE"),
    (Cmp(">", Const(3), Const(4)), "FALSE"),
    (Not(Cmp("=", Var("x"), Const(3))), "x != 3"),
    (Not(Not(Cmp("<=", Var("x"), Const(3)))), "x <= 3"),
    (Cmp("=", Var("b"), Const(1)), "b"),
    (Cmp("!=", Var("b", True), Const(1)), "!b'"),
    (Cmp("=", Var("b", True), Var("b")), "b' <-> b"),
    (Cmp("!=", Var("b"), Var("c")), "!(b <-> c)"),
    (Implies(Implies(Var("b"), Var("c")), Var("b")), "(b -> c) -> b"),
    (Implies(Var("b"), Implies(Var("c"), Var("b"))), "b -> (c -> b)"),
    (Iff(Var("b"), And((Var("c"), Var("b")))), "b <-> (c & b)"),
    (And((Or((Var("b"), Var("c"))), Var("b"))), "(b | c) & b"),
    (Or((And((Var("b"), Var("c"))), Not(Var("b")))), "(b & c) | !b"),
    (Not(And((Var("b"), Var("c")))), "!(b & c)"),
    (Var("x"), "x != 0"),
])
def test_writer_rewrites_into_what_slugs_accepts(formula, text: str) -> None:
    assert _write_one(formula, X, Y, B, C) == text


def test_booleans_in_arithmetic_are_expanded_and_mean_the_same() -> None:
    f = Cmp("=", Arith("+", Var("b"), Arith("*", Const(2), Var("c"))), Var("x"))
    text = _write_one(f, X, B, C)
    assert "+" not in text.replace("x", "")  # no Boolean is added as a number
    back = read_structuredslugs_text(f"[INPUT]\nx:0...11\nb\nc\n[SYS_TRANS]\n{text}\n", "t")
    assert equivalent(back.sys_trans[0].formula, f, {"x": (0, 11), "b": (0, 1), "c": (0, 1)})
    for val in ({"x": 3, "b": 1, "c": 1}, {"x": 2, "b": 0, "c": 1}, {"x": 2, "b": 1, "c": 1}):
        assert holds(back.sys_trans[0].formula, val) == holds(f, val)


def test_negative_domains_are_shifted_and_restored() -> None:
    z = GR1Variable("z", -3, 5, False)
    spec = GR1Spec(inputs=(z,), outputs=(), env_init=(Part(Cmp("=", Var("z"), Const(-3))),),
                   env_trans=(Part(Cmp("=", Var("z", True), Arith("-", Var("z"), Const(1)))),),
                   sys_liveness=(Part(Cmp(">=", Var("z"), Const(0))),))
    text = to_structuredslugs(spec)
    lines = text.splitlines()
    assert "z:0...8" in lines and "#@offset z -3" in lines
    assert lines[lines.index("[ENV_INIT]") + 1] == "z = 0"
    assert lines[lines.index("[ENV_TRANS]") + 1] == "z' + 1 = z"
    assert lines[lines.index("[SYS_LIVENESS]") + 1] == "z >= 3"
    back = roundtrip(spec)
    assert [(v.name, v.lo, v.hi) for v in back.inputs] == [("z", -3, 5)]
    assert spec_differences(spec, back) == []


def test_names_slugs_cannot_read_get_legal_unique_names() -> None:
    spec = _spec(GR1Variable("q[1]"), GR1Variable("q_1"), GR1Variable("X"), GR1Variable("m[-2]"),
                 GR1Variable("next"))
    assert slugs_names(spec) == {"q[1]": "q_1_", "q_1": "q_1", "X": "X_", "m[-2]": "m_m2", "next": "next_"}
    back = roundtrip(GR1Spec(inputs=spec.inputs, outputs=(),
                             env_init=(Part(And((Var("q[1]"), Not(Var("q_1")), Var("X")))),)))
    assert [v.name for v in back.inputs] == ["q[1]", "q_1", "X", "m[-2]", "next"]
    assert back.env_init[0].formula == And((Var("q[1]"), Not(Var("q_1")), Var("X")))  # chains read back flat


def test_non_linear_products_are_refused() -> None:
    with pytest.raises(UnsupportedError, match="product of two variable expressions"):
        _write_one(Cmp("=", Arith("*", Var("x"), Var("y")), Const(4)), X, Y)


# --- the structured reader ---------------------------------------------------------------------
def test_reader_precedence_and_grouping_are_slugs() -> None:
    text = "[INPUT]\na\nb\nc\n[ENV_TRANS]\na -> b -> c\na | b & c\n! a & b\na ^ b | c\na <-> b -> c\n"
    s = read_structuredslugs_text(text, "p")
    imp, orand, notand, xor, iff = (p.formula for p in s.env_trans)
    a, b, c = Var("a"), Var("b"), Var("c")
    assert imp == Implies(Implies(a, b), c)
    assert orand == Or((a, And((b, c))))
    assert notand == And((Not(a), b))
    assert xor == Not(Iff(a, Or((b, c))))
    assert iff == Iff(a, Implies(b, c))


def test_reader_integers_comparisons_next_and_prefix_lines() -> None:
    text = ("[INPUT]\nx: 3...10\nr\n[OUTPUT]\nk:0...3\ng\n[ENV_TRANS]\nx' + 1 = x | x' = x * 2 - 3\n"
            "X (r & x = 4)\n[SYS_TRANS]\n| ! r' g'\n!(k' = 2) -> k <= -1 + 4\n[SYS_LIVENESS]\nTRUE\n")
    s = read_structuredslugs_text(text, "q")
    assert [(v.name, v.lo, v.hi, v.is_bool) for v in s.inputs] == [("x", 3, 10, False), ("r", 0, 1, True)]
    assert s.env_trans[0].formula == Or((Cmp("=", Arith("+", Var("x", True), Const(1)), Var("x")),
                                         Cmp("=", Var("x", True), Arith("-", Arith("*", Var("x"), Const(2)), Const(3)))))
    assert s.env_trans[1].formula == And((Var("r", True), Cmp("=", Var("x", True), Const(4))))
    assert s.sys_trans[0].formula == Or((Not(Var("r", True)), Var("g", True)))
    assert s.sys_trans[1].formula == Implies(Not(Cmp("=", Var("k", True), Const(2))),
                                             Cmp("<=", Var("k"), Arith("+", Const(-1), Const(4))))
    assert s.sys_liveness[0].formula == TRUE
    assert s.sys_trans[0].origin == "q:11" and (s.sys_trans[0].pos.line, s.sys_trans[0].pos.col) == (11, 1)


def test_reader_reads_a_chain_far_deeper_than_pythons_recursion() -> None:
    """Regression: a 300,000-term infix line ended in a RecursionError traceback (lark's tree of a
    chain is as deep as the chain, and its conversion recursed); the chain is one n-ary node."""
    n = 5_000
    text = "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n" + " | ".join(["b'"] * (n - 1) + ["!a"]) + "\n"
    (part,) = read_structuredslugs_text(text, "long.structuredslugs").sys_trans
    assert part.formula == Or((Var("b", True),) * (n - 1) + (Not(Var("a")),))  # read as one n-ary node
    assert _error(text.replace("!a", "!c"), file="long.structuredslugs") == \
        f"6:{len(text.splitlines()[5])}: unknown variable 'c' (expected a variable declared under [INPUT] or [OUTPUT])"


def test_reader_takes_the_comment_above_a_line_as_its_origin() -> None:
    s = read_structuredslugs_text("[INPUT]\na\n[ENV_TRANS]\n# a stays\na' <-> a\n\nTRUE\n", "o")
    assert [p.origin for p in s.env_trans] == ["a stays", "o:7"]


def _error(text: str, reader=read_structuredslugs_text, file: str = "bad.structuredslugs") -> str:
    with pytest.raises(LoadError) as e:
        reader(text, file)
    assert len(e.value.diagnostics) == 1
    d = e.value.diagnostics[0]
    return f"{d.pos.line}:{d.pos.col}: {d.message}" + (f" (expected {d.expected})" if d.expected else "")


def test_reader_errors_name_line_and_column() -> None:
    assert _error("[INPUT]\na\n[ENV_TRANS]\na & bb'\n") == \
        "4:5: unknown variable 'bb' (expected a variable declared under [INPUT] or [OUTPUT])"
    assert _error("[INPUT]\na\n[ENV_TRANS]\n  a & (a | )\n").startswith("4:12: unexpected ')' (expected one of")
    assert _error("[INPUT]\na\n[ENV_TRANS]\na &\n") .startswith("4:4: the formula ends early")
    assert _error("[INPUT]\nx:0...3\n[ENV_TRANS]\nx & x'\n").startswith(
        "4:1: an integer expression stands where a formula is expected")
    assert _error("[INPUT]\nx:5...3\n").startswith("2:3: empty domain 5...3 for x")
    assert _error("[INPUT]\nx:0..3\n").startswith("2:1: bad declaration 'x:0..3'")
    assert _error("[INPUT]\na\na\n").startswith("3:1: variable a is declared twice")
    assert _error("a\n[INPUT]\n").startswith("1:1: a line before the first [SECTION] header")
    assert _error("[INPUT]\na\n[OUTPUT]\nk\n[ENV_TRANS]\na' | k'\n") == (
        "6:6: [ENV_TRANS] may not read the output next value k' "
        "(expected only current inputs, current outputs, next inputs)")
    assert _error("[INPUT]\na\n[ENV_INIT]\na'\n").startswith("4:1: [ENV_INIT] may not read the input next value a'")
    assert _error("[INPUT]\nx:0...3\ny:0...3\n[ENV_TRANS]\nx * y = 1\n").startswith(
        "5:3: a product of two variable expressions")
    assert _error("[INPUT]\na\n[ENV_TRANS]\nX a'\n").startswith("4:1: a next operator over a primed variable")
    assert _error("[INPUT]\na\n[ENV_TRANS]\na # # $\n").startswith("4:3: unexpected character '#'")


@pytest.mark.parametrize("section, why", [
    ("OBSERVABLE_INPUT", "Slugs' synthesis under incomplete information"),
    ("UNOBSERVABLE_INPUT", "Slugs' synthesis under incomplete information"),
    ("CONTROLLABLE_INPUT", "Slugs' synthesis under incomplete information"),
    ("OUTPUT_S", "Slugs' fast/slow synthesis (--IROSfastslow)"),
    ("OUTPUT_A", "Slugs' interleaving synthesis (--interleave)"),
])
def test_sections_that_change_the_game_are_refused(section: str, why: str) -> None:
    msg = _error(f"[INPUT]\na\n\n[{section}]\nb\n")
    assert msg.startswith(f"4:1: section [{section}] belongs to {why}, which this reader does not support")


def test_unknown_sections_are_refused() -> None:
    assert _error("[INPUTS]\na\n").startswith("1:1: unknown section [INPUTS] (expected one of [INPUT], [OUTPUT]")


def test_error_text_quotes_the_line_with_a_caret() -> None:
    with pytest.raises(LoadError) as e:
        read_structuredslugs_text("[INPUT]\na\n[ENV_TRANS]\n  a & zz\n", "f.structuredslugs")
    assert str(e.value).splitlines() == [
        "f.structuredslugs:4:7: error: unknown variable 'zz' (expected a variable declared under [INPUT] or [OUTPUT])",
        "      a & zz", "          ^"]


# --- the plain .slugsin reader -----------------------------------------------------------------
def test_slugsin_operators_and_memory_buffers() -> None:
    text = ("[INPUT]\na\nb\n[OUTPUT]\nc\n[SYS_TRANS]\n"
            "$ 3 & a b | ? 0 c' ! ? 1\n"        # !((a & b) | c')
            "$ 2 a $ 2 b & ? 0 a\n"             # the inner ? 0 is the inner buffer's b
            "^ a' c'\n| 1 0\n")
    s = read_slugsin_text(text, "m.slugsin")
    buf, nested, xor, const = (p.formula for p in s.sys_trans)
    for val in all_valuations(["a", "b", "c"]):
        cur = {"a": val["a"], "b": val["b"], "c": 0}
        nxt = {"a": val["a"], "b": 0, "c": val["c"]}
        assert holds(buf, cur, nxt) == (not ((val["a"] and val["b"]) or val["c"]))
        assert holds(nested, cur, nxt) == bool(val["b"] and val["a"])
        assert holds(xor, cur, nxt) == (val["a"] != val["c"])
    assert const == Or((TRUE, FALSE))
    assert [(v.name, v.is_bool) for v in s.variables] == [("a", True), ("b", True), ("c", True)]


def test_slugsin_errors() -> None:
    r = read_slugsin_text
    assert _error("[INPUT]\na\n[ENV_TRANS]\n? 0\n", r).startswith("4:1: '?' outside a memory buffer")
    assert _error("[INPUT]\na\n[ENV_TRANS]\n$ 2 a ? 1\n", r).startswith(
        "4:9: '? 1' recalls an element not read yet (1 read so far)")
    assert _error("[INPUT]\na\n[ENV_TRANS]\n& a a a\n", r).startswith("4:7: stray text after the formula: 'a'")
    assert _error("[INPUT]\na\n[ENV_TRANS]\n| a\n", r).startswith("4:4: the formula ends early (expected 1 more")
    assert _error("[INPUT]\na\n[ENV_TRANS]\n& a q\n", r).startswith("4:5: unknown variable 'q'")
    assert _error("[INPUT]\na\n[ENV_TRANS]\n$ x a\n", r).startswith("4:1: '$' must be followed by a number")
    assert _error("[INPUT]\na b\n", r).startswith("2:1: bad variable name 'a b'")
    assert _error("[INPUT]\na\n[OUTPUT]\nk\n[ENV_TRANS]\n| a k'\n", r).startswith(
        "6:5: [ENV_TRANS] may not read the output next value k'")


def test_format_detection_from_content() -> None:
    assert detect_format("[INPUT]\nx:0...3\n") == STRUCTURED
    assert detect_format("[INPUT]\na\n[ENV_TRANS]\na' = a\n") == STRUCTURED
    assert detect_format("[INPUT]\na\n[ENV_TRANS]\n| ! a a'\n$ 1 a\n") == SLUGSIN
    assert read_slugs_text("[INPUT]\na\n[ENV_TRANS]\n! a'\n", "f.txt").env_trans[0].formula == Not(Var("a", True))
    assert read_slugs_text("[INPUT]\nx:0...1\n[ENV_TRANS]\nx' = 1\n", "f.txt").inputs[0].is_bool is False
    with pytest.raises(LoadError, match="stray text"):   # the extension wins over the content
        read_slugs_text("[INPUT]\na\n[ENV_TRANS]\na & a\n", "f.slugsin")


# --- Slugs' own examples (../shared/benchmarks/external/slugs) ---------------------------------
REFUSED = {
    "fastslow/fastslow_IROS.slugsin":
        "14:1: section [OUTPUT_S] belongs to Slugs' fast/slow synthesis (--IROSfastslow), "
        "which this reader does not support",
    "interleave/interleave.slugsin":
        "14:1: section [OUTPUT_B] belongs to Slugs' interleaving synthesis (--interleave), "
        "which this reader does not support",
}


def _slugs_files() -> list[Path]:
    if not SLUGS_DIR.is_dir():
        return []
    return sorted(p for p in SLUGS_DIR.rglob("*")
                  if p.suffix in (".slugsin", ".structuredslugs", ".structureslugs", ".txt"))


@requires_shared
def test_the_shared_slugs_folder_holds_both_formats() -> None:
    files = [str(p.relative_to(SLUGS_DIR)) for p in _slugs_files()]
    assert len(files) == 30
    assert {detect_format(p.read_text()) for p in _slugs_files() if str(p.relative_to(SLUGS_DIR)) not in REFUSED} \
        == {SLUGSIN, STRUCTURED}
    for name in ("two_customer_waiter.txt", "unrealizable_waiter.txt", "unrealizable_waiter2.txt"):
        assert detect_format((SLUGS_DIR / name).read_text()) == SLUGSIN
    odd = SLUGS_DIR / "specification_debugging_examples" / "abstract_counterstrategy_example.structureslugs"
    assert detect_format(odd.read_text()) == STRUCTURED


@requires_shared
@pytest.mark.parametrize("path", _slugs_files(), ids=lambda p: str(p.relative_to(SLUGS_DIR)))
def test_every_slugs_example_is_read(path: Path) -> None:
    rel = str(path.relative_to(SLUGS_DIR))
    if rel in REFUSED:
        with pytest.raises(LoadError) as e:
            read_slugs_file(path)
        d = e.value.diagnostics[0]
        assert f"{d.pos.line}:{d.pos.col}: {d.message}" == REFUSED[rel]
        assert d.pos.file == str(path)
        return
    spec = read_slugs_file(path)
    assert spec.variables
    declared = {v.name for v in spec.variables}
    for part in ("env_init", "sys_init", "env_trans", "sys_trans", "env_liveness", "sys_liveness"):
        for p in getattr(spec, part):
            assert {v.name for v in var_refs(p.formula)} <= declared
            assert p.pos.file == str(path) and p.pos.line >= 1


@requires_shared
def test_slugs_examples_read_to_hand_checked_specifications() -> None:
    water = read_slugs_file(SLUGS_DIR / "water_reservoir.structuredslugs")
    assert [(v.name, v.lo, v.hi, v.is_bool) for v in water.outputs] == [("level", 3, 107, False), ("outflow", 0, 1, True)]
    assert [len(water.env_init), len(water.sys_init), len(water.env_trans), len(water.sys_trans)] == [2, 2, 2, 10]
    assert water.sys_trans[0].formula == Implies(
        And((Var("inflow1"), Var("inflow2"), Var("outflow"))),
        Cmp("=", Var("level", True), Arith("+", Var("level"), Const(1))))
    evasion = read_slugs_file(SLUGS_DIR / "EvasionOnGrid" / "basicEvasion.structuredslugs")
    # its [SYS_TRANS] and [ENV_TRANS] sections appear several times; their lines add up
    assert [len(evasion.sys_trans), len(evasion.env_trans)] == [11, 15]
    assert [(v.name, v.lo, v.hi) for v in evasion.inputs[:4]] == [("x", 0, 23), ("y", 0, 7), ("mox6", 0, 23), ("moy6", 0, 7)]
    res = read_slugs_file(SLUGS_DIR / "specification_debugging_examples" / "error_resilience_exampleA.structuredslugs")
    assert res.sys_trans[0].formula == Or((Not(Var("up", True)), Not(Var("down", True))))  # a prefix line
    waiter = read_slugs_file(SLUGS_DIR / "unrealizable_waiter.txt")
    assert waiter.sys_trans[0].formula == Or((Not(Var("order_rice")), Not(Var("deliver", True))))
    assert [p.formula for p in waiter.sys_liveness] == [Not(Var("deliver", True)), Var("deliver")]


@requires_shared
@pytest.mark.parametrize("path", [p for p in _slugs_files() if p.suffix != ".slugsin" and p.suffix != ".txt"],
                         ids=lambda p: p.name)
def test_slugs_structured_examples_survive_our_writer(path: Path) -> None:
    spec = read_slugs_file(path)
    assert spec_differences(spec, roundtrip(spec)) == []


def test_printer_is_total_on_rewritten_formulas() -> None:
    assert slugs_text(Implies(Var("a"), Not(Var("b")))) == "a -> !b"
    assert slugs_text(Not(Not(Var("a")))) == "!!a"


def test_a_formula_nested_past_pythons_recursion_is_written_and_reads_back() -> None:
    """Regression: ``planners show``/``export`` of a 200,000-level alternation was a RecursionError
    traceback; the rewriter and the printer now keep a stack of their own."""
    depth = 5_000
    text = "[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\n" + "& a | b " * (depth // 2) + "b'\n"
    spec = read_slugs_text(text, "deep.slugsin")
    back = read_slugs_text(to_structuredslugs(spec), "deep.structuredslugs")
    def shape(f):     # the nodes in pre-order (dataclass == recurses, so compare them in a walk)
        return [(type(n).__name__, getattr(n, "name", None), getattr(n, "primed", None)) for n in walk(f)]

    assert shape(back.sys_trans[0].formula) == shape(spec.sys_trans[0].formula)
    assert len(shape(spec.sys_trans[0].formula)) == 2 * depth + 1


def test_arithmetic_nested_past_the_writers_recursion_is_refused_at_its_line() -> None:
    """What still recurses (a comparison's sum of 10,000 terms in one chain) is refused, not a traceback."""
    text = ("[INPUT]\nx:0...3\n[OUTPUT]\nb\n[SYS_TRANS]\nb' | x' = " + " + ".join(["x"] * 5000)
            + " - " + " - ".join(["x"] * 4999) + "\n")
    spec = read_slugs_text(text, "sum.structuredslugs")
    with pytest.raises(UnsupportedError) as info:
        to_structuredslugs(spec)
    assert str(info.value).startswith("sum.structuredslugs:6:1: a formula (sum.structuredslugs:6) whose "
                                      "arithmetic is nested 10001 levels deep")


def test_flatten_chains_merges_only_chains_of_one_operator() -> None:
    a, b, c, d = (Var(x) for x in "abcd")
    inner = Or((a, And((b, And((c, d))))))
    negated = Not(Or((a, Or((b, c)))))
    nested = Or((Or((inner, negated)), d))
    assert flatten_chains(nested) == Or((a, And((b, c, d)), Not(Or((a, b, c))), d))
    chain = a
    for _ in range(50_000):
        chain = And((chain, b))
    assert flatten_chains(chain) == And((a,) + (b,) * 50_000)
    alternating = Or((And((a, b)), c))
    assert flatten_chains(alternating) == alternating


@pytest.mark.parametrize("fmt,line", [("slugsin", "| " * 20_000 + "b' " * 20_001),
                                      ("structuredslugs", " | ".join(["b'"] * 20_000))])
def test_reading_checks_a_limited_deadline(fmt: str, line: str) -> None:
    """Regression: ``planners check big.slugsin --timeout 1`` read for 3.8 s and said ok (the
    readers took no limit); now the limit is checked per line and inside a long one."""
    from adlne.errors import TimeLimitExceeded
    from adlne.limits import Deadline

    text = f"[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{line}\n"
    limit = ExpiresAfter(1)
    with pytest.raises(TimeLimitExceeded) as info:
        read_slugs_text(text, f"big.{fmt}", deadline=limit)
    assert info.value.phase == "loading: reading the Slugs file" and limit.checks == 2
    assert len(read_slugs_text(text, f"big.{fmt}", deadline=Deadline(600)).sys_trans[0].formula.args) == 20_001 \
        or fmt == "structuredslugs"
