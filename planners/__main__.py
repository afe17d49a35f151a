"""``python -m planners``: the same command line as the ``planners`` script."""

from planners.cli import main

if __name__ == "__main__":
    main(prog_name="planners")
