"""``planners compare``: every backend on one problem, the verdict of Corollary 3.1.2, and the
simulation of every controller in the world of the reference semantics.

Modules: ``runner`` (worker processes with time and memory limits), ``selection`` (which
backends), ``equivalence`` (the verdict, ``--exhaustive``), ``world`` (the reference semantics
with caches), ``controllers`` (classical plans with interrupts and replanning, strategies),
``adversary`` (the environment's best play, shortest failures), ``simulation`` (runs and counts),
``compare`` (orchestration), ``report`` (terminal, JSON, Markdown), ``plots`` (PNG pictures),
``reproduction`` (the thesis's tables 4.4 and 4.5), ``cli`` (the click commands).
"""
