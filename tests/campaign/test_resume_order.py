"""A campaign interrupted after a run and resumed, its runs in another order, gives the
table of the uninterrupted campaign, bit for bit (docs/determinism.md).

The tiny campaign's first run has four rescued steps, so the rescue's budget is
exercised too; the runs share this process's cached solvers, so whatever ran before a
run must not change it.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterator, Sequence
from pathlib import Path

import pandas as pd
import pytest

from campaign_specs import small_campaign
from vesselmpc.campaign import executors, results
from vesselmpc.campaign.config import validate_campaign_spec
from vesselmpc.campaign.jobs import RunJob, RunOutcome
from vesselmpc.campaign.runner import run_campaign

SPEC = validate_campaign_spec(tomllib.loads(small_campaign("tiny", seed=11, runs=3)))


class CampaignInterruptedError(Exception):
    """Stands for Ctrl-C or a killed campaign after its first finished run."""


def table(out: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The run and target tables without the timing columns, in run order."""
    runs = results.read_runs(out).drop(columns=list(results.TIMING_COLUMNS))
    targets = results.read_targets(out)
    return (runs.sort_values("run_id").reset_index(drop=True),
            targets.sort_values(["run_id", "target_id"]).reset_index(drop=True))


@pytest.mark.slow
@pytest.mark.acados
def test_a_resumed_campaign_in_another_order_equals_the_uninterrupted_one(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    whole = tmp_path / "whole"
    run_campaign(SPEC, whole, workers=0, plots=False)
    inline = executors.run_inline
    order: list[int] = []

    def last_first_then_stop(jobs: Sequence[RunJob]) -> Iterator[RunOutcome]:
        for outcome in inline(list(reversed(jobs))):
            order.append(int(outcome.run["index"]))
            yield outcome
            raise CampaignInterruptedError

    monkeypatch.setattr(executors, "run_inline", last_first_then_stop)
    parts = tmp_path / "parts"
    with pytest.raises(CampaignInterruptedError):
        run_campaign(SPEC, parts, workers=0, plots=False)
    assert order == [2] and len(results.finished_runs(parts)) == 1
    monkeypatch.setattr(executors, "run_inline", inline)
    resumed = run_campaign(SPEC, parts, workers=0, resume=True, plots=False)
    assert resumed.executed == 2 and resumed.skipped == 1
    (runs, targets), (runs_whole, targets_whole) = table(parts), table(whole)
    assert set(runs["status"]) == {"ok"} and len(runs) == 3
    assert runs["rescued_steps"].sum() > 0  # the rescue's budget took part
    floats = [c for c in runs_whole.columns if pd.api.types.is_float_dtype(runs_whole[c])]
    assert "min_distance_m" in floats
    pd.testing.assert_frame_equal(runs, runs_whole, check_exact=True)
    pd.testing.assert_frame_equal(targets, targets_whole, check_exact=True)
