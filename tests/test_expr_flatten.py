"""``adlne.expr.conjuncts`` / ``disjuncts``: the one flattening of ``And`` / ``Or`` trees."""

from adlne.expr import FALSE, TRUE, And, Or, Var, conjuncts, disjuncts


def test_conjuncts_flatten_nested_and_drop_true_in_order():
    a, b, c = Var("a"), Var("b"), Var("c")
    assert conjuncts(And((a, And((TRUE, b)), c))) == (a, b, c)
    assert conjuncts(TRUE) == ()
    assert conjuncts(Or((a, b))) == (Or((a, b)),)


def test_disjuncts_flatten_nested_or_drop_false_in_order():
    a, b, c = Var("a"), Var("b"), Var("c")
    assert disjuncts(Or((Or((a, FALSE)), b, c))) == (a, b, c)
    assert disjuncts(FALSE) == ()


def test_a_formula_5000_deep_is_flattened_without_recursion():
    f = Var("x0")
    for i in range(1, 5000):
        f = And((f, Var(f"x{i}")))
    assert conjuncts(f) == tuple(Var(f"x{i}") for i in range(5000))
