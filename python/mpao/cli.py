"""The ``mpao`` command that ``pip install`` puts on the PATH: the CLI itself, run in-process."""

import signal
import sys

from ._mpao import run_cli


def main() -> int:
    """Runs ``mpao`` with this process's arguments and returns its exit status."""
    # Ctrl-C ends the command as it ends the native binary, instead of waiting for Python.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    return run_cli(sys.argv)


if __name__ == "__main__":
    sys.exit(main())
