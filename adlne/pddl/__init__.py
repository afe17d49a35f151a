"""PDDL and FOND PDDL in (to the ADLnE ``Model``), ADLnE and STRIPS PDDL out.

Entry points:

- ``load_pddl(domain_path, problem_path, fairness="none") -> Model``: what the CLI calls for
  ``planners solve|compare|check DOMAIN.pddl PROBLEM.pddl``;
- ``model_to_adl(model) -> str``: ``planners convert DOMAIN PROBLEM --to adl``;
- ``export_pddl(model, out_dir) -> (domain_path, problem_path)``: ``planners export --to pddl``.

The reading of PDDL:

- accepted: STRIPS, ``:typing`` (also without the requirement, type hierarchies), ``either``
  types, constants, negative preconditions, ``=`` (resolved at grounding),
  ``or``/``imply``/``exists``/``forall`` in preconditions, goals and ``when`` conditions
  (expanded over the objects, then DNF), ``forall`` effects, conditional effects (``when``, also
  inside ``forall``), ``:derived`` predicates (non-recursive axioms, compiled into the
  conditions that use them), ``:action-costs`` (``(increase (total-cost) N)`` or a function term
  with its value in ``:init``, counted under ``(:metric minimize (total-cost))``, as Fast
  Downward does), FOND's ``oneof`` (nested ``(and (oneof A B) (oneof C D))`` gives the product:
  A&C, A&D, B&C, B&D); keywords in any case, sections in any order, actions without
  ``:parameters``, a UTF-8 byte-order mark; requirements are not enforced;
- refused with the place and the reason: other numeric fluents and effects, recursive axioms,
  durative actions, preferences, constraints, other metrics, probabilistic effects, formulas
  nested deeper than ``parse.MAX_NESTING`` (``and``/``or`` chains of one kind are flattened, so
  they may be any depth); undeclared types, objects, predicates, functions and unbound variables
  are errors;
- names: atom ``(on a b)`` is the Boolean ``var on_a_b``; action ``(pick-up a)`` is
  ``pick_up_a`` (lower case, ``-`` as ``_``; keywords get a trailing ``_``; a clash gets ``_2``);
  so the ``.adl`` text reads back to the same model; ``Action.source_name`` keeps ``(pick-up a)``
  for IPC plan files;
- meaning: every ground action is a ``SYS`` action, the environment chooses among the outcomes
  of a ``oneof``; unwritten atoms keep their value (frame and inertia); ``Init`` is the closed
  world; the goal is ``Goal`` (reached and held: the idle action keeps the state). GR(1)
  realizability of this game is *strong* solvability of the FOND problem. With
  ``fairness="outcomes"`` (``adlne.pddl.fairness``) the environment also has to be fair to
  outcomes that are retried within a window of steps: realizable then means strong-cyclic
  solvable (sound), but not every strong-cyclic problem is realizable (not complete); see that
  module for why GR(1) justice cannot say more.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import LoadError, OptionError
from ..limits import Deadline
from ..model import Model, Pos

FAIRNESS_CHOICES = ("none", "outcomes", "window")

__all__ = ["load_pddl", "load_pddl_text", "model_to_adl", "export_pddl", "FAIRNESS_CHOICES"]


def load_pddl(domain_path: str | Path, problem_path: str | Path, deadline: Deadline | None = None,
              **options: Any) -> Model:
    """Read a PDDL domain and problem file into a ``Model`` (grounding under ``deadline``).

    Options (also as strings, from ``--opt``): ``fairness=none|outcomes|window`` and, for
    ``window``, ``fairness_window=INT`` (see ``adlne.pddl.fairness``).
    """
    texts = []
    for p in (domain_path, problem_path):
        try:
            texts.append(Path(p).read_text(encoding="utf-8", errors="replace"))
        except OSError as exc:
            raise LoadError.at(Pos(str(p), 0, 0), f"cannot read the file: {exc.strerror}") from None
    return load_pddl_text(texts[0], texts[1], str(domain_path), str(problem_path), deadline, **options)


def load_pddl_text(domain_text: str, problem_text: str, domain_file: str = "<domain>",
                   problem_file: str = "<problem>", deadline: Deadline | None = None,
                   **options: Any) -> Model:
    """Like ``load_pddl`` but from texts (the file names are used in diagnostics)."""
    from .fairness import with_fairness
    from .instantiate import instantiate
    from .parse import parse_domain, parse_problem   # here: ``planfile`` (every plan's IPC text) needs no parser
    from .resolve import resolve
    from .to_model import to_model

    fairness, window = _options(options)
    domain = parse_domain(domain_text, domain_file)
    problem = parse_problem(problem_text, problem_file)
    model = to_model(instantiate(resolve(domain, problem), deadline))
    return with_fairness(model, fairness, window)


def _options(options: dict[str, Any]) -> tuple[str, int]:
    from .fairness import DEFAULT_WINDOW

    unknown = sorted(set(options) - {"fairness", "fairness_window"})
    if unknown:
        raise OptionError(f"unknown PDDL option {unknown[0]!r} (the PDDL reader has: "
                          f"fairness={'|'.join(FAIRNESS_CHOICES)}, fairness_window=INT)")
    fairness = str(options.get("fairness", "none")).strip().lower()
    if fairness not in FAIRNESS_CHOICES:
        raise OptionError(f"PDDL option fairness={fairness!r}: expected one of {', '.join(FAIRNESS_CHOICES)}")
    raw = options.get("fairness_window", DEFAULT_WINDOW)
    try:
        window = int(str(raw).strip())
    except ValueError:
        raise OptionError(f"PDDL option fairness_window={raw!r}: expected a non-negative integer") from None
    if window < 0:
        raise OptionError(f"PDDL option fairness_window={raw!r}: expected a non-negative integer")
    if "fairness_window" in options and fairness != "window":
        raise OptionError(f"PDDL option fairness_window applies to fairness=window, not fairness={fairness}")
    return fairness, window


def model_to_adl(model: Model, header: str = "") -> str:
    """The ADLnE text of a model (see ``adlne.pddl.to_adl``); ``header`` lines become comments."""
    from .to_adl import model_to_adl as write

    return write(model, header)


def export_pddl(model: Model, out_dir: str | Path, determinisation: str = "first",
                costs: bool = False) -> tuple[Path, Path]:
    """Write the classical reading of ``model`` as STRIPS ``domain.pddl`` and ``problem.pddl``."""
    from .export import export_pddl as write

    return write(model, out_dir, determinisation, costs)
