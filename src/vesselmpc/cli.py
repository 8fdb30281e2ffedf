"""The ``vesselmpc`` command line: each sub-command lives in :mod:`vesselmpc.commands`."""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from collections.abc import Sequence

from vesselmpc import __version__
from vesselmpc.commands._interrupt import exit_on_interrupt
from vesselmpc.errors import Terminated

# Module names under vesselmpc.commands, in the order of the help text.
COMMANDS = ["listing", "run", "demo", "bench", "experiment", "plot", "animate", "report",
            "campaign", "ais", "replay", "chart", "route", "live", "sil"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vesselmpc",
        description="Nonlinear MPC for surface vessels: tracking and collision avoidance.")
    parser.add_argument("--version", action="version", version=f"vesselmpc {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"vesselmpc.commands.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    with exit_on_interrupt():  # importing the commands takes a while: Ctrl-C exits at once
        parser = build_parser()
        args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except KeyboardInterrupt as exc:
        print("interrupted", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130


def entry() -> int:
    """The ``vesselmpc`` console script: :func:`main`, then Ctrl-C ignored while the
    interpreter shuts down.

    By then the command's work is done and written. Python's finalization puts back
    the default action of SIGINT, so a Ctrl-C in that window killed the finished
    process (exit -2, no message) instead of letting it exit with its code.
    """
    code = main()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return code


if __name__ == "__main__":
    sys.exit(entry())
