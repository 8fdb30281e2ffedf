"""Faults never take a campaign down: dead workers, killed parents, signals, failed starts.

The pool tests use fake run functions (no solver) in spawned workers; the ``slow``
ones run real campaigns in a subprocess and kill its processes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import pandas as pd
import psutil
import pytest

from campaign_specs import small_campaign
from vesselmpc.campaign import results
from vesselmpc.campaign.config import CampaignSpec, validate_campaign_spec
from vesselmpc.campaign.jobs import RunJob, RunOutcome
from vesselmpc.campaign.pool import SupervisedPool, death_cause
from vesselmpc.campaign.runner import run_campaign
from vesselmpc.errors import ConfigError

VESSELMPC = str(Path(sys.executable).with_name("vesselmpc"))

SMALL = small_campaign("small", seed=5, runs=6)


def small_spec() -> CampaignSpec:
    return validate_campaign_spec(tomllib.loads(SMALL))


def _job(index: int, marker: Path | None = None, pause: float = 0.0) -> RunJob:
    return RunJob(run_id=f"{index:05d}-x", index=index, campaign="fake", scenario={},
                  meta={"marker": str(marker) if marker else "", "pause": pause},
                  scoring={}, backend="none")


def _ok(job: RunJob) -> RunOutcome:
    return RunOutcome(run={"run_id": job.run_id, "index": job.index, "status": "ok",
                           "pid": os.getpid()})


def fake_run(job: RunJob) -> RunOutcome:
    """Sleeps ``pause`` s; index 1 kills its own worker once (a marker file remembers)."""
    time.sleep(float(job.meta["pause"]))
    marker = job.meta["marker"]
    if job.index == 1 and marker and not os.path.exists(marker):
        Path(marker).write_text("died once")
        os.kill(os.getpid(), signal.SIGKILL)
    return _ok(job)


def always_dying_run(job: RunJob) -> RunOutcome:
    """Index 1 kills its worker every time; the others finish."""
    if job.index == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    return _ok(job)


def test_a_run_whose_worker_dies_once_is_retried_and_the_others_are_unaffected(
        tmp_path: Path) -> None:
    jobs = [_job(i, tmp_path / "marker", pause=0.05) for i in range(6)]
    with SupervisedPool(2, run=fake_run) as pool:
        outcomes = list(pool.map_unordered(jobs))
        assert pool.restarts == 1  # the pool was refilled
    assert sorted(o.run["index"] for o in outcomes) == list(range(6))  # each exactly once
    assert all(o.ok for o in outcomes)
    assert (tmp_path / "marker").read_text() == "died once"


def test_a_run_whose_worker_dies_twice_is_failed_with_the_cause() -> None:
    jobs = [_job(i) for i in range(4)]
    told: list[str] = []
    with SupervisedPool(2, run=always_dying_run, notify=told.append) as pool:
        outcomes = {o.run["index"]: o for o in pool.map_unordered(jobs)}
    assert len(told) == 2 and "running it again" in told[0] and "recorded as failed" in told[1]
    assert sorted(outcomes) == [0, 1, 2, 3]
    assert [i for i, o in outcomes.items() if not o.ok] == [1]
    error = outcomes[1].run["error"]
    assert error.startswith("WorkerDied: worker process was killed by SIGKILL")
    assert "started 2 times" in error


def test_death_cause_names_the_signal_or_the_exit_code() -> None:
    assert death_cause(-9) == "worker process was killed by SIGKILL"
    assert death_cause(3) == "worker process exited with code 3"


def test_the_pool_leaves_no_worker_behind_when_the_consumer_stops_early() -> None:
    jobs = [_job(i, pause=2.0) for i in range(4)]
    pool = SupervisedPool(2, run=fake_run)
    stream = pool.map_unordered(jobs)
    first = next(stream)
    pids = pool.pids()
    assert first.ok and len(pids) == 2
    stream.close()  # what Ctrl-C or an exception in the consumer does
    assert pool.pids() == []
    assert not [p for p in pids if psutil.pid_exists(p)
                and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]


def test_an_unreachable_dask_scheduler_fails_fast_and_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    start = time.monotonic()
    with pytest.raises(ConfigError) as err:
        run_campaign(small_spec(), out, dask="tcp://127.0.0.1:1", plots=False)
    assert time.monotonic() - start < 60.0  # a safety net: no waiting for a connection
    assert err.value.field == "--dask" and "no Dask scheduler reachable" in err.value.problem
    assert not out.exists()
    outcome = run_campaign(small_spec(), out, workers=0, limit=1, plots=False)  # the retry
    assert outcome.executed == 1


def test_a_start_that_fails_later_is_undone(tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    from vesselmpc.campaign import executors

    def broken(*args: Any, **kwargs: Any) -> Any:
        raise OSError("the workers could not start")
        yield  # a generator, like the real executors

    monkeypatch.setattr(executors, "run_process_pool", broken)
    out = tmp_path / "existing"
    out.mkdir()
    with pytest.raises(OSError):
        run_campaign(small_spec(), out, workers=2, plots=False)
    assert list(out.iterdir()) == []  # campaign.json removed again
    monkeypatch.undo()
    assert run_campaign(small_spec(), out, workers=0, limit=1, plots=False).executed == 1


# -- real campaigns in a subprocess (slow) ------------------------------------------------

def _campaign_process(tmp_path: Path, out: Path, workers: int = 2) -> subprocess.Popen[str]:
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    return subprocess.Popen([VESSELMPC, "campaign", str(spec), "--workers", str(workers),
                             "--out", str(out), "--json", "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _workers_of(parent: psutil.Process) -> list[psutil.Process]:
    found = []
    for child in parent.children(recursive=True):
        try:
            cmd = " ".join(child.cmdline())
        except psutil.Error:
            continue
        if "spawn_main" in cmd:
            found.append(child)
    return found


def _wait_for(condition: Any, timeout: float, what: str) -> Any:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _alive(procs: list[psutil.Process]) -> list[int]:
    alive = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                alive.append(p.pid)
        except psutil.NoSuchProcess:
            pass
    return alive


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("uninterrupted")
    run_campaign(small_spec(), out, workers=2, plots=False)
    return {"runs": results.read_runs(out), "targets": results.read_targets(out)}


def _comparable(df: pd.DataFrame, drop: tuple[str, ...] = ()) -> pd.DataFrame:
    keep = [c for c in df.columns if c not in drop]
    keys = [c for c in ("run_id", "target_id") if c in keep]
    return df[keep].sort_values(keys).reset_index(drop=True)


@pytest.mark.slow
def test_killing_a_worker_gives_the_table_of_an_uninterrupted_run(
        tmp_path: Path, uninterrupted: dict[str, Any]) -> None:
    out = tmp_path / "killed"
    proc = _campaign_process(tmp_path, out)
    try:
        parent = psutil.Process(proc.pid)
        # kill the workers once the first run is stored: 4+ runs are pending, so at least
        # one worker is mid-run (the one whose run was just stored may still wait for its
        # next on a loaded machine; killing only the first in the list then hit an idle
        # worker, and no run had to be run again)
        _wait_for(lambda: list((out / "runs").glob("*.parquet")), 240, "the first run")
        for victim in _wait_for(lambda: _workers_of(parent), 30, "a worker"):
            victim.kill()
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert "warning: worker process was killed by SIGKILL during run" in stderr
    assert "running it again on a new worker" in stderr
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert summary["runs"] == 6 and summary["failures"] == 0, summary
    runs = results.read_runs(out)
    assert set(runs["status"]) == {"ok"}
    drop = (*results.TIMING_COLUMNS,)
    pd.testing.assert_frame_equal(_comparable(runs, drop),
                                  _comparable(uninterrupted["runs"], drop))
    pd.testing.assert_frame_equal(_comparable(results.read_targets(out)),
                                  _comparable(uninterrupted["targets"]))


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_no_campaign_process_outlives_its_parent(tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "orphans"
    proc = _campaign_process(tmp_path, out)
    try:
        parent = psutil.Process(proc.pid)
        workers = _wait_for(lambda: (w if len(w := _workers_of(parent)) == 2 else None), 120,
                            "two workers")
        everyone = parent.children(recursive=True)
        time.sleep(1.0)  # the workers are importing or running
        proc.send_signal(sig)
        proc.communicate(timeout=300)  # a safety net against a hang, not a latency
        if sig != signal.SIGKILL:
            assert proc.returncode in (130, 143), proc.returncode
        # the workers follow their parent (however long a loaded machine takes)
        _wait_for(lambda: not _alive(workers) and not _alive(everyone), 300,
                  "the workers to end")
    finally:
        if proc.poll() is None:
            proc.kill()


def test_an_interrupt_swallowed_by_compiled_code_still_stops_an_inline_campaign(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from vesselmpc.campaign import executors
    from vesselmpc.campaign.jobs import failed_outcome

    def swallowing(job: RunJob) -> RunOutcome:  # as CasADi can do with a KeyboardInterrupt
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            return failed_outcome(job, SystemError("returned a result with an exception set"))
        return _ok(job)

    monkeypatch.setattr(executors, "execute_run", swallowing)
    stream = executors.run_inline([_job(0), _job(1)])
    with pytest.raises(KeyboardInterrupt):
        next(stream)  # the bogus failed run is not yielded (it stays pending)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
