"""LALR parsers as lark's standalone modules: generated once per user, then loaded without importing lark.

lark's ``cache=True`` saves building the parse tables but not importing lark itself (its grammar
loader, the Earley parser, the tree tools: about 30 ms of a process that reads one small file,
``python -X importtime``). ``lark.tools.standalone`` writes a module holding only the LALR
runtime and the tables of one grammar. ``standalone(grammar, ...)`` generates it at its first
use into the user cache folder (``$PLANNERS_CACHE``, else ``$XDG_CACHE_HOME/planners``, else
``~/.cache/planners``; lark is imported then, once), writes its bytecode beside it (so that
``PYTHONDONTWRITEBYTECODE=1`` does not make every process compile 3,500 lines again), and later
processes load that bytecode. The file name carries a hash of the grammar, the options, lark's
version and Python's bytecode tag: an edited grammar or another lark gets a module of its own.
Where no cache folder is writable or the generation fails, ``standalone`` gives None and the
caller uses lark as before; a fresh clone needs no build step.
"""

from __future__ import annotations

import logging
import os
import sys
import zlib
from types import ModuleType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .limits import Deadline

log = logging.getLogger(__name__)


def cache_folder() -> str | None:
    """The user cache folder of this project, created if needed (None: none is writable)."""
    folder = os.environ.get("PLANNERS_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "planners")
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        return None
    return folder if os.access(folder, os.W_OK | os.X_OK) else None


def _lark_version() -> str | None:
    """The installed lark's version, read from its package file without importing it (None: no lark)."""
    import importlib.machinery

    spec = importlib.machinery.PathFinder.find_spec("lark")
    if spec is None or not spec.origin:
        return None
    try:
        with open(spec.origin, encoding="utf-8") as f:
            for line in f:
                if line.startswith("__version__"):
                    return line.split("=", 1)[1].strip().strip("\"'")
    except OSError:
        return None
    return None


def standalone(grammar: str, name: str, propagate_positions: bool = True,
               maybe_placeholders: bool = False) -> ModuleType | None:
    """The standalone LALR module of ``grammar`` (``Lark_StandAlone()`` builds its parser), or None.

    The parser is the one ``lark.Lark(grammar, parser="lalr", lexer="contextual",
    propagate_positions=..., maybe_placeholders=...)`` builds; its trees, tokens and
    exceptions (``UnexpectedInput`` and its kinds) are the module's own classes.
    """
    folder = cache_folder()
    version = _lark_version()
    if folder is None or version is None:
        return None
    options = f"lalr contextual propagate_positions={propagate_positions} maybe_placeholders={maybe_placeholders}"
    key = "\0".join((grammar, options, version, sys.implementation.cache_tag or "")).encode()
    stem = os.path.join(folder, f"{name}-{zlib.crc32(key):08x}{len(key):x}")   # zlib: hashlib's import costs 5-10 ms
    compiled = stem + ".pyc"
    if not os.path.isfile(compiled):
        try:
            _generate(grammar, stem, dict(propagate_positions=propagate_positions,
                                          maybe_placeholders=maybe_placeholders))
        except Exception as exc:  # noqa: BLE001 - any failure leaves the caller on lark itself
            log.debug("no standalone parser for %s: %s", name, exc)
            return None
    return _load(f"_planners_lalr_{name}", compiled)


def _generate(grammar: str, stem: str, options: dict[str, bool]) -> None:
    """Write the module and its bytecode (each through a temporary file: a parallel process sees either none or all)."""
    import io
    import py_compile

    import lark
    from lark.tools.standalone import gen_standalone

    parser = lark.Lark(grammar, parser="lalr", lexer="contextual", **options)
    out = io.StringIO()
    gen_standalone(parser, out=out)
    tmp = f"{stem}.{os.getpid()}.tmp"
    with open(tmp + ".py", "w", encoding="utf-8") as f:
        f.write(out.getvalue())
    try:
        py_compile.compile(tmp + ".py", cfile=tmp + ".pyc", dfile=stem + ".py", doraise=True)
        os.replace(tmp + ".py", stem + ".py")
        os.replace(tmp + ".pyc", stem + ".pyc")
    finally:
        for leftover in (tmp + ".py", tmp + ".pyc"):
            if os.path.exists(leftover):
                os.remove(leftover)


def _load(module_name: str, compiled: str) -> ModuleType | None:
    """The module from its bytecode file (None: unreadable or from another Python)."""
    import importlib.machinery

    loader = importlib.machinery.SourcelessFileLoader(module_name, compiled)
    module = ModuleType(module_name)        # as importlib.util.module_from_spec, without importing it
    module.__spec__ = importlib.machinery.ModuleSpec(module_name, loader, origin=compiled)
    module.__loader__, module.__file__ = loader, compiled
    sys.modules[module_name] = module          # as an import would (its dataclasses look it up)
    try:
        loader.exec_module(module)
    except Exception as exc:  # noqa: BLE001 - a damaged cache file: lark itself now, a new file next time
        del sys.modules[module_name]
        log.debug("standalone parser %s not loaded: %s", compiled, exc)
        try:
            os.remove(compiled)
        except OSError:
            pass
        return None
    return module


CHECK_EVERY = 2048
"""Tokens read between two checks of a limited ``Deadline`` while parsing (about 40 ms of lark's work)."""


def parse_within(parser: Any, text: str, deadline: "Deadline | None", phase: str) -> Any:
    """``parser.parse(text)``; under a limited ``deadline``, read token by token (lark's interactive
    parser, the same tables and errors) with the limit checked every ``CHECK_EVERY`` tokens.

    lark reads about 50,000 tokens a second, so a generated file of a million tokens is 20 s of
    one ``parse`` call; a command that loads in its own process (``check``, ``compare``,
    ``explain``) has no worker to stop, so the parse itself must give up in time.
    """
    if deadline is None or not deadline.limited:
        return parser.parse(text)
    interactive = parser.parse_interactive(text)
    for k, _ in enumerate(interactive.iter_parse(), 1):
        if k % CHECK_EVERY == 0:
            deadline.check(phase)
    return interactive.resume_parse()       # the end of input, as ``parse`` ends it
