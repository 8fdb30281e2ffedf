"""``vesselmpc bench``: the benchmarks (tracking by default, collision, scale, planner,
charts, slots, geometry, live)."""

from __future__ import annotations

import argparse

from vesselmpc.benchmarks import (
    charts,
    collision,
    geometry,
    live,
    planner,
    scale,
    slot_fill,
    tracking,
)


def _run(args: argparse.Namespace) -> int:
    if args.suite == "collision":
        return collision.main_from_args(args)
    if args.suite == "scale":
        from vesselmpc.viz.scale import plot_scale

        return scale.main_from_args(args, plot=plot_scale)
    if args.suite == "planner":
        return planner.main_from_args(args)
    if args.suite == "charts":
        return charts.main_from_args(args)
    if args.suite == "slots":
        return slot_fill.main_from_args(args)
    if args.suite == "geometry":
        return geometry.main_from_args(args)
    if args.suite == "live":
        return live.main_from_args(args)
    return tracking.main_from_args(args)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "bench", help="time the controllers: tracking (acados vs IPOPT), collision avoidance "
        "(1 or 10 targets; 1 to 30: scale), the COLREGs planner, the chart (0 to 100 "
        "polygons against open sea), the chart's slot fill alone (slots), the domain "
        "geometry (geometry) or the live runtime's fix-to-command latency (live)")
    parser.add_argument("--suite", choices=["tracking", "collision", "scale", "planner",
                                            "charts", "slots", "geometry", "live"],
                        default="tracking")
    tracking.add_arguments(parser)
    parser.add_argument("--domain", action="append", choices=["circle", "ellipse"],
                        help="collision and scale suites: restrict to these domain types")
    parser.add_argument("--duration", type=float, default=None,
                        help="collision, scale and charts suites: simulated seconds per run")
    scale.add_arguments(parser)
    charts.add_arguments(parser)
    geometry.add_arguments(parser)
    live.add_arguments(parser)
    parser.set_defaults(func=_run)
