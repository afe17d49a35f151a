"""``adlne.fastparse`` against lark's parser and ``_Builder`` (``parse_text_lark``): the same documents.

Whatever the fast reader accepts must be what lark reads, node for node and position for
position; whatever it gives up on (``Fallback``) lark reads or reports, so ``parse_text``'s
answers and errors are lark's. Compared on the examples, the fixtures, the random problems, a
random generator over the whole grammar (keywords spelled as names, Unicode operators,
comments, trailing commas, long chains and runs) and random token-level mutations of it.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from adlne.errors import LoadError, TimeLimitExceeded
from adlne.fastparse import NESTING, Fallback, parse_fast
from adlne.limits import Deadline
from adlne.parse import MAX_DEPTH, parse_text, parse_text_lark
from planners.testing.random_adl import PROFILES, random_problem_text

ROOT = Path(__file__).resolve().parent.parent


def lark_reading(text: str, file: str = "<text>"):
    """lark's document, or its error message."""
    try:
        return parse_text_lark(text, file)
    except LoadError as e:
        return ("error", str(e))


def fast_reading(text: str, file: str = "<text>"):
    """The fast reader's document, or None when it gives up."""
    try:
        return parse_fast(text, file, tuple(text.splitlines()))
    except Fallback:
        return None


def assert_alike(text: str, file: str = "<text>") -> bool:
    """The fast reader gives lark's document or gives up; True when it read the text."""
    fast = fast_reading(text, file)
    if fast is None:
        return False
    assert fast == lark_reading(text, file), text
    return True


def test_examples_and_fixtures_are_read_alike_and_fast() -> None:
    files = sorted(ROOT.glob("examples/**/*.adl")) + sorted(ROOT.glob("tests/**/*.adl"))
    assert len(files) >= 20
    for path in files:
        text = path.read_text(encoding="utf-8")
        assert assert_alike(text, str(path)), path     # none of them needs lark


@pytest.mark.parametrize("profile", PROFILES)
def test_random_problems_are_read_alike(profile: str) -> None:
    for seed in range(40):
        assert assert_alike(random_problem_text(seed, profile))


# ---- a random generator over the whole grammar ------------------------------------------------

NAMES = ["x", "y", "n", "X", "Y", "Z", "at", "fair", "FAIR", "bool", "in", "cost", "goal", "Init",
         "effects", "var", "s", "t", "PRECOND", "input"]
DECLARED = NAMES + ["forall", "exists", "true", "TRUE", "in", "domain", "Action"]   # names where lark takes no keyword
BIN = ["&", "∧", "|", "∨", "->", "→", "⇒", "<->", "↔", "⇔", "=", "!=", "≠", "<", "<=", "≤", ">",
       ">=", "≥", "+", "-", "*"]


class Gen:
    """Random ADLnE text, grammatical or nearly so, as a list of tokens."""

    def __init__(self, seed: int):
        self.r = random.Random(seed)

    def name(self) -> str:
        return self.r.choice(NAMES[:6]) if self.r.random() < 0.8 else self.r.choice(NAMES)

    def declared(self) -> str:
        return self.r.choice(DECLARED) if self.r.random() < 0.3 else self.name()

    def expr(self, d: int = 0) -> list[str]:
        r = self.r
        pick = r.randrange(14) if d < 4 else r.randrange(5)
        if pick <= 1:
            return [self.name()]
        if pick == 2:
            return [str(r.randrange(12))]
        if pick == 3:
            return [r.choice(["TRUE", "FALSE", "true", "False"])]
        if pick == 4:
            return [self.name(), "[", *self.expr(d + 1), "]"] + (["'"] if r.random() < 0.3 else [])
        if pick == 5:
            return ["(", *self.expr(d + 1), ")"]
        if pick == 6:
            out = ["("] + self.expr(d + 1)
            for _ in range(r.randrange(3)):
                out += [",", *self.expr(d + 1)]
            return out + [")"]
        if pick == 7:
            return [r.choice(["!", "¬", "-"])] * r.choice([1, 2, 3, 33, 34]) + self.operand(d + 1)
        if pick == 8:
            op, n = r.choice(["&", "|", "+", "*", "-"]), r.choice([2, 3, 31, 32, 33, 40] if d < 2 else [2, 3])
            out = self.operand(d + 1)
            for _ in range(n - 1):
                out += [op if op != "-" else r.choice("+-"), *self.operand(d + 1)]
            return out
        if pick == 9:
            return [r.choice(["forall", "exists", "∀", "∃", "Forall"]), *self.binding(d + 1),
                    *self.quant_items(d + 1), ":", *self.expr(d + 1)]
        if pick == 10:
            return ["(", "(", "(", *self.expr(d + 1), ")", ")", ")"]
        return [*self.operand(d + 1), r.choice(BIN), *self.operand(d + 1)]

    def operand(self, d: int) -> list[str]:
        """An expression, mostly in parentheses unless it is one token (so that most texts parse)."""
        e = self.expr(d)
        return ["(", *e, ")"] if len(e) > 1 and self.r.random() < 0.97 else e

    def quant_items(self, d: int) -> list[str]:
        out = []
        for _ in range(self.r.randrange(3)):
            out += [","] + (self.binding(d) if self.r.random() < 0.4 else self.expr(d))
        return out

    def binding(self, d: int) -> list[str]:
        r = self.r
        base = (["{", *self.expr(d), ",", *self.expr(d), "}"] if r.random() < 0.3
                else [*self.expr(d), "..", *self.expr(d)])
        out = [self.name(), r.choice(["in", "IN", "∈"]), *base]
        for _ in range(r.randrange(3)):
            out += [r.choice(["\\", "∖"])] + (["{", *self.expr(d), "}"] if r.random() < 0.5 else self.expr(d))
        return out

    def st(self) -> list[str]:
        r = self.r
        items = self.binding(0)
        for _ in range(r.randrange(3)):
            items += [","] + (self.binding(0) if r.random() < 0.5 else self.expr(0))
        form = r.randrange(4)
        if form == 0:
            return []
        if form == 1:
            return [r.choice(["s.t.", "S.T."]), *items]
        if form == 2:
            return ["s.t.", "(", *items, ")"]
        return ["(", *items, ")"]

    def clause_list(self) -> list[str]:
        r = self.r
        if r.random() < 0.15:
            return [r.choice(["TRUE", "FALSE", "true"])] + ([","] if r.random() < 0.3 else [])
        clauses: list[str] = []
        for k in range(r.randrange(1, 4)):
            items: list[str] = []
            for j in range(r.randrange(0, 4)):
                items += ([","] if j else []) + self.expr(0)
            clauses += ([","] if k else []) + ["{", *items, "}"]
        if r.random() < 0.3:
            clauses.append(",")
        if r.random() < 0.3:
            clauses = ["{", *clauses, "}"] + ([","] if r.random() < 0.5 else [])
        return clauses

    def statement(self) -> list[str]:
        r = self.r
        kind = r.randrange(9)
        if kind == 0:
            return [r.choice(["domain", "Domain"]), self.declared()]
        if kind == 1:
            return ["const", self.declared(), "=", *self.expr(0)]
        if kind == 2:
            out = [r.choice(["var", "input", "VAR"]), self.declared()]
            for _ in range(r.randrange(3)):
                out += ["[", *self.expr(1), "..", *self.expr(1), "]"]
            return out + [":"] + ([r.choice(["bool", "Bool"])] if r.random() < 0.5
                                  else [*self.expr(1), "..", *self.expr(1)])
        if kind == 3:
            out = ["agent", self.declared()]
            for _ in range(r.randrange(2)):
                out += ["[", *self.expr(1), "]"]
            return out + ["=", "(", self.declared(), ",", self.declared(), "[", "1", "]", ")", *self.st()]
        if kind == 4:
            return ["Init", "(", *self.clause_list(), ")"]
        if kind == 5:
            return [r.choice(["Goal", "Fairness", "Guarantee", "Assume", "goal"]), "(",
                    *self.clause_list(), ")", *self.st()]
        if kind == 6:
            return ["Penalty", "(", *self.expr(0), ",", *self.clause_list(), ")", *self.st()]
        out = ["Action", "(", self.declared()]
        for _ in range(r.randrange(3)):
            out += ["[", *self.expr(1), "]"]
        out.append(",")
        if r.random() < 0.7:
            out += [r.choice(["SYS", "ENV", "fair", "goal", "cost"])] + ([","] if r.random() < 0.8 else [])
        for _ in range(r.randrange(1, 4)):
            sec = r.randrange(3)
            if sec == 0:
                out += [r.choice(["PRECOND", "precond"]), ":", *self.clause_list()]
            elif sec == 1:
                out += [r.choice(["EFFECT", "EFFECTS", "effect"]), ":"]
                out += ([r.choice(["fair", "FAIR"])] if r.random() < 0.3 else []) + self.clause_list()
            else:
                out += ["COST", ":", *self.expr(0)] + ([","] if r.random() < 0.5 else [])
        return out + [")", *self.st()]

    def tokens(self) -> list[str]:
        out: list[str] = []
        for _ in range(self.r.randrange(1, 4)):
            out += self.statement()
        return out

    def text(self, tokens: list[str], glue: bool = False) -> str:
        r = self.r
        seps = [" ", " ", " ", "\n", "\t", "  # a comment\n", "\r\n"] + ([""] if glue else [])
        return "".join(t + r.choice(seps) for t in tokens) + r.choice(["", "\n", "# the end", "\n\n  "])

    def mutate(self, tokens: list[str]) -> list[str]:
        r = self.r
        out = list(tokens)
        for _ in range(r.randrange(1, 3)):
            i = r.randrange(len(out))
            how = r.randrange(4)
            if how == 0:
                del out[i]
            elif how == 1:
                out.insert(i, out[i])
            elif how == 2:
                out.insert(i, r.choice(BIN + NAMES + ["(", ")", "{", "}", "[", "]", ",", ":", "..", "'",
                                                      "s.t.", "é", ".", "1", "\v"]))
            else:
                j = r.randrange(len(out))
                out[i], out[j] = out[j], out[i]
        return out


@pytest.mark.parametrize("chunk", range(4))
def test_random_grammar_texts_are_read_alike(chunk: int) -> None:
    read = 0
    for seed in range(chunk * 150, chunk * 150 + 150):
        g = Gen(seed)
        read += assert_alike(g.text(g.tokens()))
    assert read >= 90          # most are read by the fast reader (the rest: lark's keywords-as-names)


@pytest.mark.parametrize("chunk", range(4))
def test_mutated_texts_are_read_alike_or_left_to_lark(chunk: int) -> None:
    errors = 0
    for seed in range(chunk * 150, chunk * 150 + 150):
        g = Gen(10_000 + seed)
        text = g.text(g.mutate(g.tokens()), glue=True)
        assert_alike(text)
        lark = lark_reading(text)
        try:
            mine = parse_text(text)
        except LoadError as e:
            mine = ("error", str(e))
        assert mine == lark, text               # the same document or the same error message
        errors += isinstance(lark, tuple)
    assert errors >= 40


# ---- the cases the reader must hand to lark, or read as lark does ------------------------------

@pytest.mark.parametrize("text", [
    "const FAIR = 1\nvar x: 0..FAIR\n",                       # examples/tgrid.adl: FAIR is a name there
    "var x: 0..3\nGoal({x = -forall, x = exists + 1})\n",     # after '-', '=' and '+' forall is a name
    "var in: bool\nGoal({in}) s.t. goal in 1..3, goal > 1\n",
    "Action(a, goal, COST: 3 EFFECT: fair {x}, {y}, PRECOND: TRUE,)\n",   # goal: a tag
    "Action(a, cost: 3)\n",                                   # cost: the section where lark takes it
    "Action(a[X], effects: {x'}) (X in {1, 2} \\ 3 \\ {2})\n",
    "var bool: bool\nvar x[1..3][0..2]: 0 .. bool\n",
    "Goal({ {x}, {}, }, ) S.T. (X ∈ 1..2, ∀ Y ∈ 1..X, Y ≠ X: ¬x[Y] ⇔ x[X])\n",
    "Goal({(((x))), ((x, y)), ((x), y), - - -3 * 2 - 1 + n})\n",
    "const bool = 2\nvar x[1..bool]: bool\n",                # bool is a keyword only as a type
    "Goal({x})\rGoal({y})\f\r\n  Goal({z})",                 # lines are counted at \\n only
    "# only a comment",
    "",
])
def test_edge_cases_are_read_alike(text: str) -> None:
    assert assert_alike(text)


@pytest.mark.parametrize("text", [
    "Goal({x} ", "Goal({x & })", "Goal({x < y < z})", "var x: bool\nvar y: é\n", "Goal({x})\v",
    "Goal({" + "(" * (NESTING + 1) + "x" + ")" * (NESTING + 1) + "})",
    "Goal({" + "x -> " * 5000 + "x})",                      # past the recursion limit: lark's path
    "var domain: bool\nGoal({x[1" + "0" * 5000 + "]})",    # int() refuses more than 4,300 digits
])
def test_what_the_reader_gives_up_on(text: str) -> None:
    assert fast_reading(text) is None


@pytest.mark.parametrize("text", ["\ufeffGoal({x})\n", "\ufeff\ufeffGoal({x})\n", "Goal({x})\ufeff"])
def test_byte_order_marks_as_before(text: str) -> None:
    """One leading mark is dropped; a second one is lark's syntax error, as it was."""
    try:
        mine = parse_text(text, "bom.adl")
    except LoadError as e:
        mine = ("error", str(e))
    assert mine == lark_reading(text, "bom.adl")
    assert isinstance(mine, tuple) == (text.count("\ufeff") > 1 or not text.startswith("\ufeff"))


@pytest.mark.parametrize("text", ["x", "x\n", "x  # the end", "x # a\n\n"])
def test_one_end_token(text: str) -> None:
    from adlne.fastlex import _lex

    assert _lex(text, None)[0] == ["NAME", "$END", "$END"]      # the file's, then the look-ahead's


def test_50000_nested_parentheses_answer_without_a_traceback() -> None:
    doc = parse_text("Goal({" + "(" * 50_000 + "x" + ")" * 50_000 + "})")
    assert doc.statements[0].clauses.clauses[0].items[0].items[0].name == "x"
    with pytest.raises(LoadError) as info:
        parse_text("Goal({" + "(x & " * 50_000 + "x" + ")" * 50_000 + "})", "deep.adl")
    assert info.value.diagnostics[0].message == f"expression nested more than {MAX_DEPTH} levels deep"


def test_depth_limit_is_the_builders() -> None:
    """Depth counted as ``_Builder`` counts it: up to ``MAX_DEPTH`` read here, past it lark's error."""
    for k in range(MAX_DEPTH - 3, MAX_DEPTH + 2):
        chain = "x -> " * k + "x"                                # k + 1 levels, no parentheses
        for goal in (chain, f"y & x[{chain}]", f"forall X in 1..({chain}): y", f"!!({chain})",
                     f"forall X in 1..3, {chain}: y"):
            text = "Goal({" + goal + "})"
            lark, fast = lark_reading(text), fast_reading(text)
            assert (fast is None) == isinstance(lark, tuple), (k, goal)
            assert fast is None or fast == lark


def test_an_expired_deadline_stops_the_reader() -> None:
    text = "var x[1..9]: bool\n" + "Goal({" + " & ".join(f"x[{i % 9 + 1}]" for i in range(30_000)) + "})\n"
    with pytest.raises(TimeLimitExceeded):
        parse_fast(text, "big.adl", (), Deadline(0))
    with pytest.raises(TimeLimitExceeded):
        parse_text(text, "big.adl", Deadline(0))
