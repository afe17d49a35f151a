"""The hypothesis profiles of the suite: ``ci`` (few examples, in ``make test``) and ``full``.

Choose one with ``HYPOTHESIS_PROFILE=full`` (or ``pytest --hypothesis-profile full``); the
default is ``ci``. Only the suite's own tests use them (``suite_settings``); other test files
keep their own settings.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                      HealthCheck.data_too_large])
settings.register_profile("ci", max_examples=30, derandomize=True, **_COMMON)
settings.register_profile("full", max_examples=400, **_COMMON)
PROFILES = ("ci", "full")


def profile_name() -> str:
    """``HYPOTHESIS_PROFILE``, else a suite profile loaded with ``--hypothesis-profile``, else ``ci``."""
    name = os.environ.get("HYPOTHESIS_PROFILE", "")
    if name in PROFILES:
        return name
    current = settings.get_current_profile_name()
    return current if current in PROFILES else "ci"


def suite_settings(**overrides) -> settings:
    """The settings of the chosen profile, with ``overrides``."""
    return settings(settings.get_profile(profile_name()), **overrides)
