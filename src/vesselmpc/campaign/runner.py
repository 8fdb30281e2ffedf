"""Run a campaign: generate, execute (pool or Dask), store, resume, summarise, plot.

Output directory layout::

    OUT/campaign.json           the specification and its digest
    OUT/runs/<run_id>.parquet   one row per finished run (ok or failed)
    OUT/targets/<run_id>.parquet one row per target of the run
    OUT/summary.json, summary.md the summary of the runs of this campaign
    OUT/solver.log              the solvers' messages, under a header line per run
    OUT/plots/*.png             score histograms, minimum distance against DCPA
    OUT/scenarios/*.toml        the generated scenarios (``write_scenarios=True``)

Run ids are ``{index:05d}-{hash of the scenario}``: ``resume`` skips every run of the
campaign that already has a run file (failed ones too, unless ``retry_failed``), and
refuses a directory written with a different specification.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vesselmpc.campaign import executors, results
from vesselmpc.campaign.config import CampaignSpec
from vesselmpc.campaign.jobs import make_job
from vesselmpc.campaign.output import prepare_output, undo_failed_start
from vesselmpc.campaign.pool import terminate_on_sigterm
from vesselmpc.campaign.summary import summarize
from vesselmpc.encounters.generator import write_scenarios as write_scenario_files
from vesselmpc.errors import ConfigError
from vesselmpc.json_output import dumps
from vesselmpc.solver_output import LOG_NAME


@dataclass
class CampaignOutcome:
    """What :func:`run_campaign` did: counts, timing, the summary and written files."""

    out_dir: Path
    summary: dict[str, Any]
    executed: int
    skipped: int
    failed_now: int
    wall_time: float
    files: list[Path] = field(default_factory=list)

    @property
    def runs_per_minute(self) -> float | None:
        """Runs executed in this call per minute of wall time (None when none ran)."""
        if self.executed == 0 or self.wall_time <= 0:
            return None
        return 60.0 * self.executed / self.wall_time

    def json_summary(self) -> dict[str, Any]:
        """The one-line summary of ``vesselmpc campaign --json``."""
        s = self.summary
        return {"runs": s["runs"], "collisions": s["collisions"],
                "collisions_avoidable": s["collisions_avoidable"],
                "collision_rate": s["collision_rate"], "failures": s["failures"],
                "mean_score": s["mean_score"], "solver_messages": s["solver_messages"],
                "runs_per_minute": self.runs_per_minute,
                "executed": self.executed, "skipped": self.skipped,
                "out": str(self.out_dir)}


def _check_directory(out: Path, spec: CampaignSpec, resume: bool) -> None:
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", f"{out} exists and is not a directory")
    marker = out / "campaign.json"
    done = results.finished_runs(out) if out.is_dir() else {}
    if not resume:
        if not done:
            return  # nothing finished yet (e.g. a start that failed): nothing to lose
        raise ConfigError("--out", f"{out} already holds a campaign ({len(done)} runs); "
                          "pass --resume to continue it or choose another directory")
    if marker.exists():
        try:
            stored = json.loads(marker.read_text()).get("digest")
        except (ValueError, AttributeError, UnicodeDecodeError):
            raise ConfigError("--resume", f"{marker} is not a campaign record (unreadable "
                              "JSON); use another --out") from None
        if stored != spec.digest():
            raise ConfigError("--resume", f"{out} was written with another specification "
                              f"(digest {stored} != {spec.digest()}); use another --out")


def _warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr, flush=True)


def _progress_bar(total: int, enabled: bool, desc: str) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="run", file=sys.stderr, disable=not enabled,
                dynamic_ncols=True, smoothing=0.1)


def run_campaign(spec: CampaignSpec, out_dir: str | Path, *, workers: int | None = None,
                 dask: str | None = None, resume: bool = False, retry_failed: bool = False,
                 limit: int | None = None, progress: bool = False, plots: bool = True,
                 write_scenarios: bool = False) -> CampaignOutcome:
    """Execute the campaign's pending runs and summarise all of its finished runs.

    Args:
        spec: the validated specification.
        out_dir: results directory (created).
        workers: worker processes (default: CPU count); 0 runs in this process
            (ignored with ``dask``).
        dask: ``"local"`` for a LocalCluster of ``workers``, or a scheduler address.
        resume: continue a campaign already in ``out_dir``.
        retry_failed: with ``resume``, run failed runs again.
        limit: execute at most this many pending runs (the rest stays pending).
        progress: show a progress bar with ETA on stderr.
        plots: draw the summary plots into ``OUT/plots``.
        write_scenarios: also write the generated scenarios as TOML files.
    """
    out = Path(out_dir)
    _check_directory(out, spec, resume)
    if dask is not None:
        executors.check_dask_address(dask)
    created = prepare_output(out)
    with terminate_on_sigterm(), undo_failed_start(out, created) as started:
        return _execute(spec, out, started, workers=workers, dask=dask,
                        retry_failed=retry_failed, limit=limit, progress=progress, plots=plots,
                        write_scenarios=write_scenarios)


def _execute(spec: CampaignSpec, out: Path, started: list[bool], *, workers: int | None,
             dask: str | None, retry_failed: bool, limit: int | None, progress: bool,
             plots: bool, write_scenarios: bool) -> CampaignOutcome:
    from vesselmpc import __version__

    (out / "campaign.json").write_text(json.dumps(
        {"digest": spec.digest(), "vesselmpc": __version__,
         "spec": spec.model_dump(mode="json")}, indent=1))
    generated = spec.generate()
    files: list[Path] = []
    if write_scenarios:
        files += write_scenario_files(generated, out / "scenarios")
    done = results.finished_runs(out)
    skip = {rid for rid, status in done.items() if status == "ok" or not retry_failed}
    scoring = spec.scoring.as_dict()
    # the workers append their solver messages to OUT/solver.log, unless they may run
    # on other machines (a Dask scheduler address): there they are counted only
    local = dask is None or dask == "local"
    log = str((out / LOG_NAME).resolve()) if local else None
    pending = [make_job(g, spec.campaign.name, scoring, spec.campaign.backend, log)
               for g in generated if g.run_id not in skip]
    skipped = len(generated) - len(pending)
    if limit is not None:
        pending = pending[:max(0, limit)]
    n_workers = (os.cpu_count() or 1) if workers is None else workers
    if dask is not None:
        stream = executors.run_dask(pending, dask, max(1, n_workers))
    elif n_workers <= 0:
        stream = executors.run_inline(pending)
    else:
        stream = executors.run_process_pool(pending, n_workers, notify=_warn)
    start = time.perf_counter()
    executed = failed = 0
    bar = _progress_bar(len(pending), progress, spec.campaign.name)
    try:
        for outcome in stream:
            results.write_run(out, outcome.run, outcome.targets)
            started[0] = True
            executed += 1
            failed += 0 if outcome.ok else 1
            bar.update(1)
            bar.set_postfix(failed=failed, refresh=False)
    finally:
        bar.close()
    wall = time.perf_counter() - start
    started[0] = True
    summary = finalize(out, spec, [g.run_id for g in generated], plots=plots, files=files)
    return CampaignOutcome(out_dir=out, summary=summary, executed=executed, skipped=skipped,
                           failed_now=failed, wall_time=wall, files=files)


def finalize(out: Path, spec: CampaignSpec, run_ids: list[str], plots: bool = True,
             files: list[Path] | None = None) -> dict[str, Any]:
    """Summarise the finished runs among ``run_ids``; write summary files and plots."""
    from vesselmpc.campaign.summary import format_summary

    ids = set(run_ids)
    runs = results.read_runs(out)
    runs = runs[runs["run_id"].isin(ids)].sort_values("index").reset_index(drop=True)
    targets = results.read_targets(out)
    targets = targets[targets["run_id"].isin(ids)].sort_values(["index", "target_id"])
    summary = summarize(runs, targets)
    summary["campaign"] = spec.campaign.name
    summary["planned"] = len(run_ids)
    for variant in spec.variants:
        if variant.name in summary.get("per_variant", {}):
            summary["per_variant"][variant.name]["settings"] = dict(variant.settings)
    _write_atomic(out / "summary.json", dumps(summary, indent=1))
    _write_atomic(out / "summary.md", format_summary(summary) + "\n")
    written = files if files is not None else []
    if plots and len(runs):
        from vesselmpc.viz.campaign_plots import plot_campaign

        written += plot_campaign(runs, targets, out / "plots",
                                 separation=spec.generator.domain.circle_separation)
        if summary.get("per_variant"):
            from vesselmpc.viz.campaign_plots import plot_link_sweep

            sweep = plot_link_sweep(summary["per_variant"], out / "plots" / "link_sweep.png")
            written += [] if sweep is None else [sweep]
    return summary


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
