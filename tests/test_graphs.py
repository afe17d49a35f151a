"""``adlne.graphs.components``: Tarjan's components on hand-checked graphs, with and without a restriction."""

from adlne.graphs import components


def test_components_come_reverse_topological_in_stack_order():
    # 0 -> 1 -> 2 -> 1, 2 -> 3: {1, 2} reaches {3}, 0 reaches both
    graph = [[1], [2], [1, 3], []]
    assert components(range(4), graph) == [[3], [1, 2], [0]]


def test_a_restriction_cuts_the_edges_that_leave_it():
    # without node 2 the cycle 1 -> 2 -> 1 is gone
    graph = [[1], [2], [1, 3], []]
    assert components([0, 1, 3], graph, {0, 1, 3}) == [[1], [0], [3]]
