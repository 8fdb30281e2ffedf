"""``vesselmpc route info FILE.rtz`` and ``vesselmpc route write RUN_DIR``: RTZ routes.

``info`` validates an RTZ file (IEC 61174, schema 1.1) and lists its waypoints, legs
(cross-track limits, speeds, length) and schedule. ``write`` writes the route the own
ship planned and sailed in a finished run (``vesselmpc run --out RUN_DIR``), with its
manoeuvres: the own ship's track reduced to its turns (Ramer-Douglas-Peucker,
``--tolerance`` m), each waypoint with its arrival time and the leg's mean speed, each
leg with the cross-track limits of the scenario route's leg nearest its middle (a route
read from an RTZ file with limits: ``reference.xtd_m``), validated against the schema
before it is written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.commands._output import add_json_flag, emit_json, write_output
from vesselmpc.errors import ConfigError, VesselMPCError


def _run_info(args: argparse.Namespace) -> int:
    from vesselmpc.rtz.route import read_rtz

    try:
        info = {"file": args.file, **read_rtz(args.file).info()}
    except VesselMPCError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        emit_json(info)
        return 0
    print(f"{info['name'] or '(no name)'}  {info['file']}")
    print(f"  {info['waypoints']} waypoints, {info['length_nm']:.2f} NM")
    for p in info["points"]:
        line = f"  {p['id']:>4} {p['lat_deg']:12.7f} {p['lon_deg']:13.7f}"
        leg = p.get("leg")
        if leg is not None:
            xtd = (f"xtd port {_show(leg['portside_xtd_nm'])} stbd "
                   f"{_show(leg['starboard_xtd_nm'])} NM")
            speed = _show(leg["planned_speed_kn"] if leg["planned_speed_kn"] is not None
                          else leg["speed_max_kn"])
            line += f"  leg {p['leg_length_nm']:.3f} NM, {xtd}, speed {speed} kn"
            if leg["eta"] is not None:
                line += f", eta {leg['eta']}"
        print(line + (f"  {p['name']}" if p["name"] else ""))
    return 0


def _show(value: float | None) -> str:
    return "-" if value is None else f"{value:g}"


def planned_route(record: Any, tolerance: float, name: str) -> Any:
    """The own ship's route of a finished run as an :class:`~vesselmpc.rtz.route.RtzRoute`
    (the module docstring)."""
    from vesselmpc.ais.link import DEFAULT_EPOCH
    from vesselmpc.evaluation.route import signed_leg_offsets
    from vesselmpc.rtz.route import RtzRoute, RtzWaypoint
    from vesselmpc.scenario.replay import simplify
    from vesselmpc.scenario.schema import Scenario

    scenario = Scenario.model_validate(record.scenario)
    frame = scenario.frame()
    t = np.asarray(record.fine_t, dtype=float)
    xy = np.asarray(record.fine_x, dtype=float)[:, :2]
    kept = simplify(xy, tolerance)
    index = [int(np.flatnonzero((xy == p).all(axis=1))[0]) for p in kept]
    ref = record.scenario.get("reference", {})
    limits, nominal = ref.get("xtd_m"), ref.get("waypoints")
    waypoints = []
    for k, i in enumerate(index):
        lat, lon = frame.to_geodetic(float(xy[i, 0]), float(xy[i, 1]))
        speed = None
        xtd: tuple[float | None, float | None] = (None, None)
        if k > 0:
            j = index[k - 1]
            legs = np.hypot(*np.diff(xy[j:i + 1], axis=0).T).sum()
            speed = float(legs / max(t[i] - t[j], 1e-9))
            if limits and nominal is not None:  # the limits of the route's nearest leg
                middle = (xy[j] + xy[i])[None, :] / 2.0
                leg, _ = signed_leg_offsets(middle, np.asarray(nominal, dtype=float))
                port, starboard = limits[int(leg[0])]
                xtd = (port, starboard)
        waypoints.append(RtzWaypoint(id=k + 1, lat_deg=lat, lon_deg=lon,
                                     name=f"WP{k + 1}", speed=speed,
                                     eta=DEFAULT_EPOCH + float(t[i]),
                                     portside_xtd=xtd[0], starboard_xtd=xtd[1]))
    return RtzRoute(name=name, waypoints=tuple(waypoints), vessel_name=record.own.get("vessel"))


def _run_write(args: argparse.Namespace) -> int:
    def make() -> tuple[Path, dict[str, Any]]:
        from vesselmpc.rtz.route import write_rtz
        from vesselmpc.sim.recording import SimulationRecord

        if not args.tolerance > 0.0:
            raise ConfigError("--tolerance", f"must be > 0 m, got {args.tolerance!r}")
        try:
            record = SimulationRecord.load(Path(args.run))
        except (FileNotFoundError, KeyError, ValueError) as exc:
            raise ConfigError(args.run, f"cannot read a record of `vesselmpc run --out`: "
                              f"{exc}") from None
        route = planned_route(record, args.tolerance, record.name)
        return write_rtz(route, args.out), {"waypoints": len(route.waypoints)}

    return write_output(make, args.out, args.json)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("route", help="RTZ routes (IEC 61174): read one, or "
                                   "write the route a run planned and sailed")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    info = actions.add_parser("info", help="validate an RTZ file and list its waypoints, "
                              "legs and schedule")
    info.add_argument("file", metavar="FILE.rtz", help="the RTZ file")
    add_json_flag(info, "the route's description")
    info.set_defaults(func=_run_info)
    write = actions.add_parser("write", help="the own ship's route of a finished run, "
                               "with its manoeuvres, as a validated RTZ file")
    write.add_argument("run", metavar="RUN_DIR", help="a folder of `vesselmpc run --out`")
    write.add_argument("--out", required=True, metavar="FILE.rtz", help="the file to write")
    write.add_argument("--tolerance", type=float, default=10.0, metavar="M",
                       help="largest distance of the track from the written legs, m "
                       "(default 10)")
    add_json_flag(write, "the file written")
    write.set_defaults(func=_run_write)
