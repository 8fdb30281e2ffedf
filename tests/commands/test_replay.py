"""``vesselmpc replay FILE.nmea``: the own ship's NMPC against recorded AIS traffic."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vesselmpc.ais.replay import load_recording
from vesselmpc.ais.sample import OWN_MMSI, SAMPLE_PATH
from vesselmpc.cli import main
from vesselmpc.scenario.replay import build_replay, simplify

AIS_KEYS = {"lines", "decoded", "bad_checksum", "malformed", "non_ais", "tracks"}


def test_route_simplification_keeps_corners_only() -> None:
    line = np.array([[0.0, 0.0], [100.0, 1.0], [200.0, -1.0], [300.0, 0.0], [300.0, 300.0]])
    assert simplify(line, 25.0).tolist() == [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]]


def test_replay_of_the_sample_starts_where_the_own_ship_is() -> None:
    replay = build_replay(load_recording(str(SAMPLE_PATH)))
    assert replay.own_mmsi == OWN_MMSI  # from the AIVDO reports
    scenario = replay.scenario
    assert scenario.own_ship.initial.heading_deg == pytest.approx(0.0, abs=0.1)
    assert scenario.own_ship.initial.surge == pytest.approx(10 * 1852 / 3600, abs=0.03)
    assert len(scenario.reference.waypoints) == 2  # northbound on a straight line
    ids = [t.id for t in replay.traffic.targets]
    assert ids == ["257000201", "257000202", "257000203"]  # the own ship is no target
    radii = [t.domain.radius for t in replay.traffic.targets if t.domain is not None]
    assert radii == [100.0, 75.0, 40.0]  # 1.25 L from the static data, at least 40 m
    assert replay.traffic.heard(-10.0) == []  # nothing received before the start
    heard = replay.traffic.heard(60.0)
    assert {h.track.id for h in heard} == set(ids)
    coaster = replay.traffic.targets[0]
    truth = coaster.kinematics(60.0)[0]
    seen = next(h for h in heard if h.track.id == coaster.id)
    assert float(np.hypot(*(seen.track.position - truth[:2]))) < 5.0


@pytest.mark.parametrize("argv, needle", [
    (["--route", "58.8,10.49"], "--route: only with --own-start"),
    (["--own-start", "58.76,10.49,0,10"], "--route: required"),
    (["--own-start", "58.76,10.49,0", "--route", "58.8,10.49"], "--own-start: expected"),
    (["--own-start", "58.76,10.49,0,10", "--own-mmsi", "1", "--route", "58.8,10.49"],
     "either --own-mmsi or --own-start"),
    (["--own-start", "58.76,10.49,0,10", "--route", "north"], "--route: expected LAT,LON"),
    (["--own-start", "58.76,10.49,0,99", "--route", "58.8,10.49"], "SPEED_KN"),
    (["--own-mmsi", "123"], "--own-mmsi 123: needs at least two position reports"),
    (["--duration", "-5"], "--duration"),
    (["--set", "collision.domain=square"], "collision.domain"),
])
def test_bad_arguments_get_one_error_line(argv: list[str], needle: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(SAMPLE_PATH), *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("error: ") and needle in captured.err
    assert "Traceback" not in captured.err


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(tmp_path / "none.nmea"), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "none.nmea" in err


@pytest.mark.slow
@pytest.mark.acados
def test_replay_of_the_shipped_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "replay"
    assert main(["replay", str(SAMPLE_PATH), "--json", "--out", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)  # stdout is one JSON document
    assert set(summary["ais"]) >= AIS_KEYS
    assert {k: summary["ais"][k] for k in AIS_KEYS} == {
        "lines": 256, "decoded": 246, "bad_checksum": 1, "malformed": 2, "non_ais": 3,
        "tracks": 3}
    assert summary["collision"] is False and summary["domain_violations"] == 0
    assert len(summary["targets"]) == 3 and summary["steps"] > 100
    for name in ("summary.json", "record.json", "trajectory.png", "report.html",
                 "solver.log"):
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text())["ais"] == summary["ais"]


@pytest.mark.slow
@pytest.mark.acados
def test_replay_from_a_given_start_and_route(capsys: pytest.CaptureFixture[str]) -> None:
    # the sample's own ship's start, but heading north-west to a waypoint 2 km away
    assert main(["replay", str(SAMPLE_PATH), "--own-start", "58.763449,10.490654,315,8",
                 "--route", "58.7762,10.4560", "--duration", "300", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["own_mmsi"] is None and summary["collision"] is False
    assert summary["steps"] == 60
    assert summary["ais"]["tracks"] == 3
