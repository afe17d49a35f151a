"""The equivalence suite: every installed backend against the reference semantics (issue 8).

Run it for every installed backend with ``pytest tests/equivalence``, for one with
``pytest tests/equivalence --backend NAME`` (an entry point of ``planners.backends``, or
``MODULE:FACTORY``). ``HYPOTHESIS_PROFILE=ci`` (the default) keeps the random problems few;
``HYPOTHESIS_PROFILE=full`` runs many more. See tests/equivalence/README.md.
"""
