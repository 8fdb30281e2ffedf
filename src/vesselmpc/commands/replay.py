"""``vesselmpc replay FILE.nmea``: the own ship's NMPC against recorded AIS traffic."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from vesselmpc.commands._interrupt import exit_on_interrupt
from vesselmpc.commands._output import add_json_flag, keep_solver_messages
from vesselmpc.commands._results import input_error, output_error, report_summary, write_results
from vesselmpc.conventions import KNOT
from vesselmpc.errors import ConfigError, VesselMPCError
from vesselmpc.json_output import finite
from vesselmpc.outputs import StagedDirectory
from vesselmpc.solver_output import SolverOutput, capture_solver_output


def _numbers(text: str, count: int, option: str, form: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ConfigError(option, f"expected {form}, got {text!r}")
    return values


def _position(text: str, option: str) -> tuple[float, float]:
    lat, lon = _numbers(text, 2, option, "LAT,LON in deg")
    if abs(lat) > 85.0 or abs(lon) > 180.0:
        raise ConfigError(option, f"latitude within +-85 deg and longitude within +-180 deg, "
                          f"got {text!r}")
    return lat, lon


def own_start(args: argparse.Namespace) -> Any:
    """The ``--own-start``/``--route`` own ship (None: from the recording's reports)."""
    from vesselmpc.scenario.replay import OwnStart

    if args.own_start is None:
        if args.route:
            raise ConfigError("--route", "only with --own-start (with --own-mmsi the route "
                              "is the own ship's recorded track)")
        return None
    if args.own_mmsi is not None:
        raise ConfigError("--own-start", "give either --own-mmsi or --own-start, not both")
    if not args.route:
        raise ConfigError("--route", "required with --own-start: at least one LAT,LON "
                          "waypoint")
    lat, lon, course_deg, speed_kn = _numbers(args.own_start, 4, "--own-start",
                                              "LAT,LON,COURSE_DEG,SPEED_KN")
    _position(f"{lat},{lon}", "--own-start")
    if not 0.5 <= speed_kn <= 40.0:
        raise ConfigError("--own-start", f"SPEED_KN must be within 0.5-40 kn, got {speed_kn:g}")
    route = [_position(p, "--route") for p in args.route]
    return OwnStart(lat, lon, math.radians(course_deg), speed_kn * KNOT, route)


def _run(args: argparse.Namespace) -> int:
    with exit_on_interrupt():
        return _replay(args)


def _replay(args: argparse.Namespace) -> int:
    from vesselmpc.ais.replay import load_recording
    from vesselmpc.commands.run import format_summary
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.scenario.replay import build_replay
    from vesselmpc.sim.runner import run_scenario

    solver = SolverOutput()
    staged: StagedDirectory | None = None
    try:
        path = Path(args.file)
        if not path.is_file():
            raise ConfigError(str(path), "no such NMEA file")
        if args.duration is not None and not (math.isfinite(args.duration)
                                              and args.duration > 0):
            raise ConfigError("--duration", f"must be a positive number of s, got "
                              f"{args.duration!r}")
        start = own_start(args)
        recording = load_recording(str(path))
        replay = build_replay(recording, own_mmsi=args.own_mmsi, start=start,
                              duration=args.duration, overrides=args.set or [])
        if args.out:
            staged = StagedDirectory(args.out)
        with capture_solver_output() as solver:
            record = run_scenario(replay.scenario, backend=args.backend,
                                  traffic=replay.traffic)
        summary = finite(run_summary(record))
        summary["own_mmsi"] = replay.own_mmsi
        summary["origin"] = {"lat_deg": replay.traffic.frame.lat0_deg,
                             "lon_deg": replay.traffic.frame.lon0_deg}
        summary["solver_messages"] = solver.messages
        record.summary = summary
        if staged is not None:
            write_results(record, summary, solver, staged, plots=not args.no_plots,
                          report_title=f"vesselmpc replay {record.name}")
        else:
            keep_solver_messages(solver, None)
    except (VesselMPCError, FileNotFoundError) as exc:
        return input_error(str(exc), staged, solver)
    except OSError as exc:
        return output_error(exc, staged, args.out)
    return report_summary(summary, args, format_summary)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "replay", help="run the own ship's NMPC against the traffic of a recorded NMEA file")
    parser.add_argument("file", metavar="FILE.nmea", help="recorded AIVDM/AIVDO sentences")
    parser.add_argument("--own-mmsi", type=int, default=None, metavar="N",
                        help="the own ship: its reports give the start and the route "
                        "(default: the AIVDO reports)")
    parser.add_argument("--own-start", metavar="LAT,LON,COURSE_DEG,SPEED_KN",
                        help="the own ship's start instead (deg, deg, deg, kn); needs --route")
    parser.add_argument("--route", nargs="+", metavar="LAT,LON",
                        help="waypoints after --own-start (deg)")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="simulated time, s (default: to the file's last report)")
    parser.add_argument("--backend", choices=["acados", "ipopt"], default=None,
                        help="solver backend (default acados)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override a field of the generated scenario, e.g. "
                        "collision.domain=ellipse")
    parser.add_argument("--out", metavar="DIR",
                        help="write record, summary, plots and report.html here")
    add_json_flag(parser, "the summary, with the file's AIS counts under 'ais'")
    parser.add_argument("--no-plots", action="store_true",
                        help="do not draw plots (nor the report) into --out")
    parser.set_defaults(func=_run)
