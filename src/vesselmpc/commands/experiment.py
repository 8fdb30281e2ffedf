"""``vesselmpc experiment NAME``: reproduce a numerical study of the source.

``vesselmpc experiment ndo [--json] [--dt DT]`` runs section 5.5 (the disturbance
observer) and prints our figures beside the published ones; with ``--json`` stdout is
instead one JSON document with keys ``table_5_1`` and ``table_5_2`` (rows
``{"K_w", "iae", "published", ...}``) and the case 1 settling times.

``vesselmpc experiment lag [--json] [--plot PNG] [--quick] ...`` runs the actuator-lag,
hull-mismatch and sensor-noise sweep of issue 12 (:mod:`vesselmpc.experiments.lag`);
with ``--json`` stdout is exactly one JSON document (runs and acceptance checks), the
table goes to stderr.

``vesselmpc experiment seamanship [--json] [--workers N] [--set NAME,...] [--limit N]
[--out DIR]`` runs issue 27's acceptance (:mod:`vesselmpc.experiments.seamanship`):
the shipped campaigns of each chosen set through the campaign runner, resumed in
``OUT/<campaign>`` (so a second call runs only what is missing), and the
``multi_target`` scenario; it prints each acceptance line with PASS/FAIL. With
``--json`` stdout is one JSON document ``{"lines": [...], "campaigns": {...}, "pass"}``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from vesselmpc.commands._output import add_json_flag, emit_json, keep_solver_messages
from vesselmpc.control.backends import DEFAULT_BACKEND, builtin_backends
from vesselmpc.errors import ConfigError, VesselMPCError
from vesselmpc.solver_output import SolverOutput, capture_solver_output


def _run_ndo(args: argparse.Namespace) -> int:
    from vesselmpc.experiments.ndo import run_ndo_experiment

    try:
        result = run_ndo_experiment(dt=args.dt)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        emit_json(result.to_dict())
    else:
        print(result.format_tables())
    return 0


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}")\
            from None


def _names(choices: tuple[str, ...]) -> Callable[[str], list[str]]:
    def parse(text: str) -> list[str]:
        names = [v.strip() for v in text.split(",") if v.strip()]
        bad = [n for n in names if n not in choices]
        if bad or not names:
            raise argparse.ArgumentTypeError(f"choose from {list(choices)}, got {text!r}")
        return names
    return parse


def _run_lag(args: argparse.Namespace) -> int:
    from vesselmpc.experiments import lag

    lags = args.lags if args.lags is not None else ([0.0, 2.0, 4.0] if args.quick
                                                    else list(lag.LAGS))
    plants = args.plants or (["nominal", "mismatch+"] if args.quick else list(lag.PLANTS))
    noise = None if args.gnss_std == 0.0 and args.heading_std_deg == 0.0 else (
        args.gnss_std, args.heading_std_deg)
    cases = lag.sweep_cases(lags, args.references or list(lag.REFERENCES), plants,
                            args.modes or list(lag.MODES), noise, gain=args.gain)
    solver = SolverOutput()
    try:
        if any(v < 0 for v in lags):
            raise ConfigError("--lags", f"time constants must be >= 0 s, got {lags}")
        with capture_solver_output() as solver:  # acados prints to fd 1
            result = lag.run_lag_sweep(
                cases, duration=args.duration, steady_window=args.steady_window,
                backend=args.backend,
                progress=lambda i, n, c: print(f"[{i}/{n}] {c.plant} {c.reference} lag "
                                               f"{c.lag:g} s {c.mode}", file=sys.stderr))
            records = None
            if args.mechanism is not None:
                records = lag.mechanism_records(lag=max(lags), plant=plants[0],
                                                backend=args.backend, duration=args.duration)
    except VesselMPCError as exc:
        keep_solver_messages(solver, None)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    keep_solver_messages(solver, None)
    checks = lag.acceptance(result)
    checks["solver_messages"] = solver.messages
    text = result.format_table() + "\n\n" + lag.format_acceptance(checks)
    print(text, file=sys.stderr if args.json else sys.stdout)
    if args.plot is not None:
        from vesselmpc.viz.lag_sweep import plot_lag_sweep

        written = plot_lag_sweep(result, args.plot)
        print(f"wrote {written}", file=sys.stderr)
    if args.mechanism is not None and records is not None:
        from vesselmpc.viz.lag_sweep import plot_lag_mechanism

        print(f"wrote {plot_lag_mechanism(records, args.mechanism)}", file=sys.stderr)
    if args.json:
        document = result.to_dict()
        document["acceptance"] = checks
        emit_json(document)
    return 0


def _run_seamanship(args: argparse.Namespace) -> int:
    from vesselmpc.api import run
    from vesselmpc.campaign import results
    from vesselmpc.campaign.config import load_campaign_spec
    from vesselmpc.campaign.runner import run_campaign
    from vesselmpc.experiments import seamanship as study
    from vesselmpc.json_output import dumps
    from vesselmpc.paths import campaign_dir

    sets: list[str] = args.sets or list(study.SETS)
    out: Path = args.out
    tables: dict[str, study.CampaignTables] = {}
    campaigns: dict[str, dict[str, object]] = {}
    scenario_summary = None
    try:
        if args.limit is not None and args.limit < 0:
            raise ConfigError("--limit", f"must be >= 0, got {args.limit}")
        if args.workers is not None and args.workers < 0:
            raise ConfigError("--workers", f"must be >= 0, got {args.workers}")
        for name in dict.fromkeys(c for s in sets for c in study.SETS[s]):
            print(f"campaign {name} -> {out / name}", file=sys.stderr)
            # the shipped file, whatever the working directory holds under that name
            spec = load_campaign_spec(campaign_dir() / f"{name}.toml")
            outcome = run_campaign(spec, out / name, workers=args.workers,
                                   resume=True, limit=args.limit, progress=not args.json,
                                   plots=False)
            tables[name] = study.CampaignTables(results.read_runs(outcome.out_dir),
                                                results.read_targets(outcome.out_dir),
                                                outcome.summary)
            campaigns[name] = {"out": str(outcome.out_dir), "runs": outcome.summary["runs"],
                               "planned": outcome.summary.get("planned"),
                               "executed": outcome.executed, "failures":
                               outcome.summary["failures"]}
        if "multi_target" in sets:
            print(f"scenario {study.SCENARIO}", file=sys.stderr)
            result = run(study.SCENARIO)
            scenario_summary = result.summary
            (out / study.SCENARIO).mkdir(parents=True, exist_ok=True)
            (out / study.SCENARIO / "summary.json").write_text(dumps(scenario_summary,
                                                                     indent=1))
    except VesselMPCError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    lines = [x for s in sets for x in study.set_lines(s, tables, scenario_summary)]
    text = study.format_lines(lines)
    print(text, file=sys.stderr if args.json else sys.stdout)
    if args.json:
        emit_json({"lines": lines, "campaigns": campaigns,
                   "pass": all(x["pass"] for x in lines)})
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("experiment",
                                   help="reproduce a numerical study of the source")
    studies = parser.add_subparsers(dest="study", metavar="STUDY", required=True)
    ndo = studies.add_parser(
        "ndo", help="section 5.5: disturbance observer, Tables 5.1 and 5.2",
        description="Section 5.5 of the source: the nonlinear disturbance observer on the "
                    "simplified model driven by (5.26); case 1 settling, Tables 5.1 and 5.2.")
    add_json_flag(ndo, "the tables and settling times instead of the text")
    ndo.add_argument("--dt", type=float, default=0.01,
                     help="plant grid step in s, dividing 1 s (default 0.01)")
    ndo.set_defaults(func=_run_ndo)
    from vesselmpc.experiments import lag

    sweep = studies.add_parser(
        "lag", help="issue 12: actuator lag, hull mismatch and sensor noise (NMPC-NDO)",
        description="Closed-loop sweep of the plant's actuator lag on the straight and circle "
                    "references, nominal and mismatched hulls, with the observer off, fed the "
                    "command, fed the estimated delivered force, and with the lag in the "
                    "prediction; steady-state position error over the last window.")
    add_json_flag(sweep, "the runs and the acceptance checks (the table goes to stderr)")
    sweep.add_argument("--plot", type=Path, default=None, help="write the lag-sweep PNG here")
    sweep.add_argument("--mechanism", type=Path, default=None,
                       help="also write the time-series PNG of the first plant at the largest "
                            "lag (plain NMPC, NDO fed the command, NDO + lag model)")
    sweep.add_argument("--quick", action="store_true",
                       help="lags 0, 2, 4 s on the nominal and mismatch+ plants only")
    sweep.add_argument("--lags", type=_floats, default=None,
                       help=f"actuator time constants, s (default {','.join(map(str, lag.LAGS))})")
    sweep.add_argument("--plants", type=_names(lag.PLANTS), default=None,
                       help=f"plants, comma-separated, from {','.join(lag.PLANTS)}")
    sweep.add_argument("--references", type=_names(lag.REFERENCES), default=None,
                       help="references: straight,circle")
    sweep.add_argument("--modes", type=_names(lag.MODES), default=None,
                       help=f"controller modes from {','.join(lag.MODES)}")
    sweep.add_argument("--gnss-std", type=float, default=2.0,
                       help="GNSS noise of the noisy runs, m (0 with --heading-std-deg 0: none)")
    sweep.add_argument("--heading-std-deg", type=float, default=0.5,
                       help="heading noise of the noisy runs, deg")
    sweep.add_argument("--gain", type=float, default=0.1, help="observer gain K_w, 1/s")
    sweep.add_argument("--duration", type=float, default=900.0, help="run length, s")
    sweep.add_argument("--steady-window", type=float, default=300.0,
                       help="steady-state window at the end of each run, s")
    sweep.add_argument("--backend", default=DEFAULT_BACKEND, choices=builtin_backends(),
                       help="solver backend")
    sweep.set_defaults(func=_run_lag)
    from vesselmpc.experiments import seamanship

    sea = studies.add_parser(
        "seamanship", help="issue 27: alterations, holding, passing distance, route, rule 17",
        description="Runs the shipped campaigns of each acceptance set of issue 27 with the "
                    "campaign runner (resumed in OUT/<campaign>) and the multi_target "
                    "scenario, and prints every acceptance figure against its threshold.")
    add_json_flag(sea, "the acceptance lines and the campaigns (the text goes to stderr)")
    sea.add_argument("--set", dest="sets", type=_names(tuple(seamanship.SETS)), default=None,
                     metavar="NAME[,NAME...]",
                     help=f"acceptance sets, comma-separated, from {','.join(seamanship.SETS)} "
                          "(default: all)")
    sea.add_argument("--workers", type=int, default=None,
                     help="worker processes per campaign (default: CPU count; 0: in this "
                          "process)")
    sea.add_argument("--limit", type=int, default=None,
                     help="execute at most N pending runs of each campaign (the figures "
                          "cover the runs finished so far)")
    sea.add_argument("--out", type=Path, default=Path("results") / "seamanship",
                     help="results directory, one subdirectory per campaign (default "
                          "results/seamanship)")
    sea.set_defaults(func=_run_seamanship)
