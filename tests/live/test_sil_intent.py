"""Intent exchange in software in the loop: the liar's route messages reach ``vesselmpc
live`` as ``!AIVDM`` over the AIS socket, the lie is flagged with an ``ALR`` and in the
summary, the own plan goes out as ``BBM`` to the simulated transponder; nothing is left
running."""

from __future__ import annotations

import json
from pathlib import Path

import psutil
import pytest

from vesselmpc.cli import main

pytestmark = [pytest.mark.slow, pytest.mark.acados]


def test_sil_flags_the_liar_with_an_alarm_and_sends_the_own_route(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sil"
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    assert main(["sil", "intent_crossing_liar", "--time-factor", "20", "--json",
                 "--no-plots", "--out", str(out), "--set", "scenario.duration=300"]) == 0
    summary = json.loads(capsys.readouterr().out)
    (target,) = summary["targets"]
    assert not summary["collision"] and summary["domain_violations"] == 0
    mismatch = target["intent_mismatch"]
    assert mismatch is not None and mismatch["detected_s"] < 120.0
    assert mismatch["cross_track_m"] > 100.0  # beyond the tolerance: it kept its course
    intent = summary["intent"]
    assert intent["targets"]["T1"]["routes_received"] >= 5
    assert intent["ships"]["T1"]["intent"] == "liar"
    assert intent["ships"]["own ship"]["messages"] >= 300.0 / 30.0
    live = (out / "live" / "nmea.log").read_text().splitlines()
    sil = (out / "sil_nmea.log").read_text()
    assert any(" < !AIVDM" in line for line in live)
    raised = [line for line in live if "$VMALR" in line and ",005,A," in line]
    assert raised, "the mismatch alarm"
    assert any(" > !VMBBM" in line for line in live) and "< !VMBBM" in sil
    assert "intent mismatch: T1 left its broadcast route" in (out / "live" / "live.log"
                                                              ).read_text()
    after = {p.pid for p in psutil.Process().children(recursive=True)}
    assert after <= before  # the live child and its planner process are gone


def test_sil_two_ship_exchange_reaches_the_targets_planner(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from vesselmpc.sim.recording import SimulationRecord

    out = tmp_path / "sil"
    assert main(["sil", "intent_crossing", "--time-factor", "20", "--json", "--no-plots",
                 "--out", str(out), "--set", "scenario.duration=300"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["targets"][0]["intent_mismatch"] is None
    assert summary["intent"]["targets"]["T1"]["plans_on_route"] > 0  # live used T1's
    seen = SimulationRecord.load(out).intent["own_ship_seen_by"]["T1"]  # type: ignore[index]
    assert seen["routes_received"] >= 300.0 / 30.0 - 1  # the BBM, as transmitted
    assert seen["plans_on_route"] > 0 and seen["intent_mismatch"] is None
