"""``vesselmpc campaign SPEC``: generated encounters at scale, scored per run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vesselmpc.commands._output import add_json_flag, emit_json
from vesselmpc.solver_output import LOG_NAME, SolverOutput, append_log, capture_solver_output


def _positive_or_zero(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _run(args: argparse.Namespace) -> int:
    from vesselmpc.campaign.config import load_campaign_spec
    from vesselmpc.campaign.runner import run_campaign
    from vesselmpc.campaign.summary import format_summary
    from vesselmpc.encounters.generator import write_scenarios
    from vesselmpc.errors import VesselMPCError
    from vesselmpc.outputs import check_output_dir

    # the runs log their own solver messages (OUT/solver.log, under a line per run);
    # this catches whatever else reaches file descriptor 1 meanwhile
    stray = SolverOutput()
    out = Path(args.out or ".")
    try:
        spec = load_campaign_spec(args.spec)
        out = Path(args.out or f"campaign-{spec.campaign.name}")
        if args.generate_only:
            check_output_dir(out)
            files = write_scenarios(spec.generate(), out / "scenarios")
            if args.json:
                emit_json({"scenarios": len(files), "out": str(out / "scenarios")})
            else:
                print(f"{len(files)} scenarios written to {out / 'scenarios'}")
            return 0
        progress = not args.no_progress and sys.stderr.isatty()
        with capture_solver_output() as stray:
            outcome = run_campaign(spec, out, workers=args.workers, dask=args.dask,
                                   resume=args.resume, retry_failed=args.retry_failed,
                                   limit=args.limit, progress=progress,
                                   plots=not args.no_plots,
                                   write_scenarios=args.write_scenarios)
    except (VesselMPCError, FileNotFoundError) as exc:
        if stray.text.strip():
            print(stray.text.strip("\n"), file=sys.stderr)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"error: --out: the campaign in {out} failed: {exc.strerror or exc}{where}",
              file=sys.stderr)
        return 2
    append_log(out / LOG_NAME, stray.text, header="campaign (outside the runs)")
    summary = outcome.json_summary()
    summary["solver_messages"] = (summary.get("solver_messages") or 0) + stray.messages
    if args.json:
        emit_json(summary)
    else:
        print(format_summary(outcome.summary))
        rate = outcome.runs_per_minute
        print(f"\nexecuted {outcome.executed} runs ({outcome.failed_now} failed), skipped "
              f"{outcome.skipped}; " + (f"{rate:.1f} runs/min; " if rate else "")
              + f"results in {outcome.out_dir}; {summary['solver_messages']} solver "
              f"messages in {outcome.out_dir / LOG_NAME}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "campaign", help="run a campaign of generated encounters and score every run",
        description="Generate encounters from a campaign file (TOML), simulate them on a "
                    "process pool or a Dask cluster, store results as Parquet, summarise.")
    parser.add_argument("spec", help="campaign file, or the name of a shipped campaign")
    parser.add_argument("--workers", type=_positive_or_zero, default=None, metavar="N",
                        help="worker processes (default: CPU count; 0: in this process)")
    parser.add_argument("--dask", metavar="ADDRESS|local", default=None,
                        help="run on Dask: 'local' starts a LocalCluster of N workers, an "
                             "address connects to a scheduler")
    parser.add_argument("--out", metavar="DIR", help="results directory "
                        "(default: ./campaign-<name>)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the campaign in --out, skipping finished runs")
    parser.add_argument("--retry-failed", action="store_true",
                        help="with --resume: run the failed runs again")
    parser.add_argument("--limit", type=_positive_or_zero, default=None, metavar="N",
                        help="execute at most N pending runs")
    add_json_flag(parser, "the summary")
    parser.add_argument("--no-plots", action="store_true", help="do not draw the plots")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--write-scenarios", action="store_true",
                        help="also write the generated scenarios to OUT/scenarios")
    parser.add_argument("--generate-only", action="store_true",
                        help="only write the generated scenarios (TOML) to OUT/scenarios")
    parser.set_defaults(func=_run)
