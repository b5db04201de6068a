"""``python -m locodyn``: the ``locodyn`` command (see :mod:`locodyn.cli`)."""

from locodyn.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
