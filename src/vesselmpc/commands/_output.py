"""Shared by the commands: ``--json`` output and the solvers' messages.

With ``--json`` a command's standard output is exactly one JSON document (no
``NaN``/``Infinity`` tokens); its human-readable text goes nowhere or to stderr.
The solvers' C messages never reach standard output (see
:mod:`vesselmpc.solver_output`): a command stores them in its results directory as
``solver.log``, or relays them to stderr when it has none.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vesselmpc.errors import VesselMPCError
from vesselmpc.json_output import dumps
from vesselmpc.solver_output import LOG_NAME, SolverOutput


def add_json_flag(parser: argparse.ArgumentParser, what: str) -> None:
    """The ``--json`` option: print ``what`` as the one JSON document on stdout."""
    parser.add_argument("--json", action="store_true",
                        help=f"print {what} as one JSON document (the only output on stdout)")


def emit_json(value: Any) -> None:
    """Print ``value`` as one JSON line on stdout (non-finite numbers as null)."""
    print(dumps(value), flush=True)


def report_files(files: list[Path], as_json: bool) -> None:
    """The files a command wrote: ``{"files": [...]}`` with ``--json``, else one per line."""
    if as_json:
        emit_json({"files": [str(f) for f in files]})
    else:
        for f in files:
            print(f)


def write_output(make: Callable[[], tuple[Path, dict[str, Any]]], out: str,
                 as_json: bool) -> int:
    """Run ``make`` (it writes the file ``out`` and returns its path and the JSON fields
    beside ``files``) and report it: the path, or the JSON document. A refused input,
    or a file that cannot be written, is one ``error:`` line and exit 2."""
    try:
        path, extra = make()
    except OSError as exc:
        print(f"error: --out: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except VesselMPCError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if as_json:
        emit_json({"files": [str(path)], **extra})
    else:
        print(path)
    return 0


def add_results_argument(parser: argparse.ArgumentParser) -> None:
    """The positional ``RESULTS_DIR`` of the commands that read a saved run."""
    parser.add_argument("results", metavar="RESULTS_DIR",
                        help="directory written by `vesselmpc run --out`")


def keep_solver_messages(solver: SolverOutput, out: Path | None) -> Path | None:
    """Write the messages to ``out/solver.log`` (returned), or relay them to stderr."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        path = out / LOG_NAME
        path.write_text(solver.text, encoding="utf-8")
        return path
    solver.relay()
    return None
