"""The search loop's share: A* with LM-cut in the Python loop (LM-cut in its kernel) against the
search kernel, CPU seconds in one process, same expansions and plan.

    python -m benchmarks.goap_loop_share gripper/task04 elevators/task03 ...   (STRIPS tasks)
"""
import sys
import time
from pathlib import Path

from adlne.grounding import ground
from adlne.pddl import load_pddl
from planners.backends.goap import heuristics as H
from planners.backends.goap.bitset import BitTask, SuccessorGenerator
from planners.backends.goap.search import best_first, kernel_best_first
from planners.backends.goap.search_kernel import KernelSearch
S = str(Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "external" / "strips") + "/"
for name in sys.argv[1:]:
    d, t = name.split("/")
    bt = BitTask.of(ground(load_pddl(S + d + "/domain.pddl", S + d + f"/{t}.pddl"), relevance=True))
    ks = KernelSearch(bt, "lmcut")
    ks.evaluate(bt.initial)                 # numba's one-off costs before the clocks
    h = H.make("lmcut", bt, "numba")
    h(bt.initial)
    c = time.process_time(); a = best_first(bt, h, "astar"); py = time.process_time() - c
    c = time.process_time(); b = kernel_best_first(ks); k = time.process_time() - c
    print(f"{name}: python loop + LM-cut kernel {py:.2f} s CPU, search kernel {k:.2f} s CPU, "
          f"expansions {a.stats.expansions} / {b.stats.expansions}, evaluated {a.stats.evaluated} / {b.stats.evaluated}, "
          f"same plan {a.ops == b.ops}")
