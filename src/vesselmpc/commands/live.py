"""``vesselmpc live CONFIG``: the controller on the wall clock on a ship's network."""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from pathlib import Path
from types import FrameType

from vesselmpc.commands._output import add_json_flag, emit_json, keep_solver_messages
from vesselmpc.commands._results import input_error
from vesselmpc.control.backends import builtin_backends
from vesselmpc.errors import ConfigError, VesselMPCError
from vesselmpc.paths import resolve_scenario
from vesselmpc.solver_output import SolverOutput, capture_solver_output


def _positive(value: float | None, option: str) -> None:
    if value is not None and (not math.isfinite(value) or value <= 0.0):
        raise ConfigError(option, f"must be a positive number, got {value!r}")


def _run(args: argparse.Namespace) -> int:
    from vesselmpc.live.runtime import LiveRuntime
    from vesselmpc.scenario.loader import load_scenario

    stop = threading.Event()

    def _stop(signum: int, frame: FrameType | None) -> None:
        stop.set()

    previous = {sig: signal.signal(sig, _stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    solver = SolverOutput()
    run_dir = Path(args.out) if args.out else Path("runs") / time.strftime(
        "live-%Y%m%d-%H%M%S")
    try:
        _positive(args.time_factor, "--time-factor")
        _positive(args.duration, "--duration")
        path = resolve_scenario(args.config)
        scenario = load_scenario(path, args.set or [])
        with capture_solver_output() as solver:  # acados prints to fd 1
            try:
                runtime = LiveRuntime(scenario, run_dir, args.time_factor, args.backend,
                                      resume=args.resume)
            except ConfigError as exc:
                raise ConfigError(exc.field, exc.problem + f" (in {path})") from None
            print(f"vesselmpc live: listening on {', '.join(runtime.cfg.inputs)}, "
                  f"writing to {', '.join(runtime.cfg.outputs)}; logs in {run_dir}",
                  file=sys.stderr, flush=True)
            summary = runtime.run(stop, args.duration)
    except (VesselMPCError, FileNotFoundError) as exc:
        return input_error(str(exc), None, solver)
    except OSError as exc:
        print(f"error: --out: cannot write to {run_dir}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    keep_solver_messages(solver, run_dir)
    if args.json:
        emit_json({"run_dir": str(run_dir), **summary})
    else:
        print(f"{summary['steps']} steps, {summary['deadline_misses']} deadline misses, "
              f"{summary['fail_safe_steps']} fail-safe steps; logs in {run_dir}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "live", help="run the controller on the wall clock over NMEA 0183 (docs/live.md)")
    parser.add_argument("config", help="scenario TOML (or a shipped scenario's name): the "
                        "controller's settings and its [live] section")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override a field, e.g. live.inputs=['udp://0.0.0.0:10110']")
    parser.add_argument("--backend", choices=builtin_backends(), default=None,
                        help="solver backend (default: the scenario's controller.backend)")
    parser.add_argument("--out", metavar="DIR",
                        help="run directory (default: runs/live-DATE-TIME)")
    parser.add_argument("--time-factor", type=float, default=1.0, metavar="F",
                        help="live seconds per wall second between fixes (software in the "
                        "loop; default 1)")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="stop after S s on the live clock (default: run until "
                        "SIGINT/SIGTERM)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the clock of the run in --out (its live_state.json)")
    add_json_flag(parser, "the run's summary")
    parser.set_defaults(func=_run)
