"""``vesselmpc sil SCENARIO``: software in the loop, ``vesselmpc live`` as a child."""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
import threading
from pathlib import Path
from types import FrameType
from typing import Any

from vesselmpc.commands._output import add_json_flag
from vesselmpc.commands._results import input_error, output_error, report_summary, write_results
from vesselmpc.control.backends import builtin_backends
from vesselmpc.errors import VesselMPCError
from vesselmpc.json_output import finite
from vesselmpc.outputs import StagedDirectory
from vesselmpc.paths import resolve_scenario
from vesselmpc.solver_output import SolverOutput

LIVE_KEYS = ("deadline_misses", "skipped_steps", "late_fallbacks", "fail_safe_steps",
             "dead_reckoning_steps")
"""The child's counts added to the summary."""


INTERRUPT_EXIT = 130
"""Exit status of a run stopped by Ctrl-C or SIGTERM (its partial results written)."""


def _run(args: argparse.Namespace) -> int:
    """The first SIGINT or SIGTERM ends the run at the next plant step: the child is
    stopped, and the record of the time simulated so far is summarised and written as
    at the end (``"interrupted": true``, exit 130). A second one, or one before the
    first plant step, unwinds at once (the child stopped, the staging directory
    removed, nothing written)."""
    stop = threading.Event()

    def _signal(signum: int, frame: FrameType | None) -> None:
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()
        print("interrupted: stopping at the next step and keeping the run so far",
              file=sys.stderr, flush=True)

    previous = {sig: signal.signal(sig, _signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _sil(args, stop)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return INTERRUPT_EXIT
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _sil(args: argparse.Namespace, stop: threading.Event) -> int:
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.live.sil import run_sil

    solver = SolverOutput()
    staged: StagedDirectory | None = None
    scratch: tempfile.TemporaryDirectory[str] | None = None
    try:
        path = resolve_scenario(args.scenario)
        if args.out:
            staged = StagedDirectory(args.out)
            run_dir = staged.path
        else:
            scratch = tempfile.TemporaryDirectory(prefix="vesselmpc-sil-")
            run_dir = Path(scratch.name)
        run = run_sil(path, args.set or [], args.time_factor, run_dir,
                      backend=args.backend, transport=args.transport, stop=stop)
        record, live = run.record, run.live
        summary: dict[str, Any] = finite(run_summary(record))
        summary.update({key: live[key] for key in LIVE_KEYS})
        summary["latency_ms"] = live["latency_ms"]
        summary["step_ms"] = live["step_ms"]
        summary["time_factor"] = args.time_factor
        summary["transport"] = args.transport
        summary["interrupted"] = run.interrupted
        record.summary = summary
        if staged is not None:
            write_results(record, summary, solver, staged, plots=not args.no_plots)
    except (VesselMPCError, FileNotFoundError) as exc:
        return input_error(str(exc), staged, solver)
    except OSError as exc:
        return output_error(exc, staged, args.out)
    except KeyboardInterrupt:
        if staged is not None:
            staged.discard()
        raise
    finally:
        if scratch is not None:
            scratch.cleanup()
    code = report_summary(summary, args, _format)
    return INTERRUPT_EXIT if run.interrupted else code


def _format(summary: dict[str, Any]) -> str:
    lat = summary["latency_ms"]
    stopped = " (interrupted)" if summary.get("interrupted") else ""
    return (f"scenario {summary['scenario']}: {summary['steps']} steps{stopped} at time factor "
            f"{summary['time_factor']:g} over {summary['transport']}\n"
            f"  min_distance_m {summary.get('min_distance_m')}, collision "
            f"{summary.get('collision')}, domain_violations {summary.get('domain_violations')}\n"
            f"  deadline_misses {summary['deadline_misses']}, latency ms median "
            f"{lat['median']}, p99 {lat['p99']}, max {lat['max']}")


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "sil", help="software in the loop: the scenario's world over localhost sockets, "
        "`vesselmpc live` as a child (docs/live.md)")
    parser.add_argument("scenario", help="scenario file (TOML) or a shipped scenario's name")
    parser.add_argument("--time-factor", type=float, default=1.0, metavar="F",
                        help="sim seconds per wall second (default 1: real time)")
    parser.add_argument("--transport", choices=("udp", "tcp"), default="udp",
                        help="localhost UDP datagrams (default) or TCP streams")
    parser.add_argument("--backend", choices=builtin_backends(), default=None,
                        help="solver backend (default: the scenario's controller.backend)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override a scenario field (both sides get it)")
    parser.add_argument("--out", metavar="DIR", help="write the record, summary, plots and "
                        "both sides' NMEA logs here")
    parser.add_argument("--no-plots", action="store_true", help="do not draw plots into --out")
    add_json_flag(parser, "the summary: the keys of `vesselmpc run --json`, deadline_misses "
                  "and latency_ms {median, p99, max}")
    parser.set_defaults(func=_run)
