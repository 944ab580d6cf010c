"""``python -m rangemi``: the command line (see :mod:`rangemi.cli`)."""

from .cli import main

if __name__ == "__main__":
    main()
