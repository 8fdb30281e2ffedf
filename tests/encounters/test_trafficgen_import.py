"""TrafficSituation files written by DNV trafficgen 0.9.1 itself (current schema:
position, sog and cog only on the waypoints). Regenerate them with
tools/make_trafficgen_fixtures.py."""

from __future__ import annotations

import json
from pathlib import Path

import pymap3d
import pytest

from vesselmpc.cli import main
from vesselmpc.conventions import KNOT
from vesselmpc.encounters.traffic_situation import (
    ImportOptions,
    load_traffic_situation,
    read_traffic_situation,
    ship_start,
    traffic_situation_to_data,
)
from vesselmpc.errors import ConfigError

DATA = Path(__file__).parent / "data" / "trafficgen"
FILES = sorted(DATA.glob("*.json"))
TARGETS = {"head_on": 1, "overtaking": 1, "crossing_give_way": 1, "crossing_stand_on": 1,
           "overtaken": 1, "two_targets": 2, "three_targets": 3}


def test_every_situation_kind_is_there() -> None:
    assert sorted(p.stem for p in FILES) == sorted(TARGETS)
    for path in FILES:
        raw = json.loads(path.read_text())
        assert raw["trafficgenVersion"] == "0.9.1"
        assert "position" not in raw["ownShip"]["initial"]  # the current form


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_trafficgen_file_imports_from_its_waypoints(path: Path) -> None:
    raw = json.loads(path.read_text())
    scenario = load_traffic_situation(path)
    assert len(scenario.targets) == TARGETS[path.stem]
    own_wps = raw["ownShip"]["waypoints"]
    lat0, lon0 = own_wps[0]["position"]["lat"], own_wps[0]["position"]["lon"]
    assert scenario.own_ship.initial.surge == pytest.approx(own_wps[0]["leg"]["sog"] * KNOT)
    assert scenario.own_ship.initial.heading_deg == raw["ownShip"]["initial"]["heading"]
    n1, e1, _ = pymap3d.geodetic2ned(own_wps[1]["position"]["lat"],
                                     own_wps[1]["position"]["lon"], 0.0, lat0, lon0, 0.0)
    assert scenario.reference.waypoints[0] == [0.0, 0.0]
    assert scenario.reference.waypoints[1] == pytest.approx([n1, e1], abs=1e-6)
    for target, ship in zip(scenario.targets, raw["targetShips"], strict=True):
        wp = ship["waypoints"]
        n, e, _ = pymap3d.geodetic2ned(wp[0]["position"]["lat"], wp[0]["position"]["lon"],
                                       0.0, lat0, lon0, 0.0)
        assert target.waypoints is not None
        assert target.waypoints[0] == pytest.approx([n, e], abs=1e-6)
        assert target.speed == pytest.approx(wp[0]["leg"]["sog"] * KNOT)
        dims = ship["static"]["dimensions"]
        assert (target.length, target.beam) == (dims["length"], dims["width"])
        # size sets the domain: 1.25 L per ship (40 m for the source's 32 m ship)
        assert target.domain is not None and target.domain.radius == pytest.approx(
            max(40.0, 1.25 * dims["length"]))


def test_course_from_waypoints_matches_trafficgen_heading() -> None:
    ts = read_traffic_situation(DATA / "head_on.json")
    start = ship_start(ts.target_ships[0], "targetShips.0")
    assert start.heading is not None
    assert abs((start.cog - start.heading + 180.0) % 360.0 - 180.0) < 0.5
    assert start.sog == 7.0


def test_sized_ellipse_domains_and_defaults_for_unsized_targets(tmp_path: Path) -> None:
    data = traffic_situation_to_data(read_traffic_situation(DATA / "two_targets.json"),
                                     ImportOptions(domain="ellipse"))
    lengths = [t["length"] for t in data["targets"]]
    for target, length in zip(data["targets"], lengths, strict=True):
        assert target["domain"]["semi_major"] == pytest.approx(max(96.0, 3.0 * length))
    raw = json.loads((DATA / "head_on.json").read_text())
    del raw["targetShips"][0]["static"]["dimensions"]
    unsized = tmp_path / "unsized.json"
    unsized.write_text(json.dumps(raw))
    (target,) = load_traffic_situation(unsized).targets
    assert target.domain is None and target.length is None  # the own ship's domain


def test_missing_fields_without_waypoints_name_the_field(tmp_path: Path) -> None:
    raw = json.loads((DATA / "head_on.json").read_text())
    raw["targetShips"][0]["waypoints"] = raw["targetShips"][0]["waypoints"][:1]
    del raw["targetShips"][0]["initial"]["heading"]
    bad = tmp_path / "one_waypoint.json"
    bad.write_text(json.dumps(raw))
    with pytest.raises(ConfigError) as cog:
        load_traffic_situation(bad)
    assert cog.value.field == "targetShips.0.initial.cog"
    raw["ownShip"] = {"initial": {"heading": 0.0}}
    bad.write_text(json.dumps(raw))
    with pytest.raises(ConfigError) as pos:
        load_traffic_situation(bad)
    assert pos.value.field == "ownShip.initial.position"


def test_run_command_reads_json_and_reports_errors(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "broken.json"
    bad.write_text("{ not json")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "broken.json" in err and "not valid JSON" in err
    other = tmp_path / "scenario_without_suffix"
    other.write_text(json.dumps({"ownShip": {"initial": {"heading": 0.0}}}))
    assert main(["run", str(other)]) == 2
    assert "ownShip.initial.position" in capsys.readouterr().err
    assert main(["run", str(DATA / "head_on.json"), "--set", "scenario.duration=oops"]) == 2
    assert "scenario.duration" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_trafficgen_situations_run_collision_free(path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["collision"] is False and summary["domain_violations"] == 0
    assert summary["solver_failures"] == 0
    if path.stem == "head_on":
        (target,) = summary["targets"]
        assert target["passing_side"] == "port" and summary["first_course_change"] == "starboard"
    if path.stem == "crossing_give_way":
        assert summary["first_course_change"] == "starboard"
