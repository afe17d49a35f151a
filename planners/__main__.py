"""``python -m planners``: the same command line as the ``planners`` script."""

from planners.lean import run

if __name__ == "__main__":
    run(prog_name="planners")
