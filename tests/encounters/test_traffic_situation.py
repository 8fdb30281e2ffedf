"""Import of hand-written TrafficSituation JSON files (tests/encounters/data)."""

from __future__ import annotations

import json
from pathlib import Path

import pymap3d
import pytest

from vesselmpc.conventions import KNOT
from vesselmpc.encounters.traffic_situation import (
    ImportOptions,
    load_traffic_situation,
    parse_traffic_situation,
    read_traffic_situation,
    traffic_situation_to_data,
)
from vesselmpc.errors import ConfigError

DATA = Path(__file__).parent / "data"


def _ned(lat: float, lon: float) -> list[float]:
    """The library's tangent-plane NED at the head-on file's origin (60 N, 5 E)."""
    n, e, _ = pymap3d.geodetic2ned(lat, lon, 0.0, 60.0, 5.0, 0.0)
    return [float(n), float(e)]


def test_head_on_file_imports_own_ship_reference_and_targets() -> None:
    scenario = load_traffic_situation(DATA / "head_on_two_targets.json")
    own = scenario.own_ship.initial
    assert (own.north, own.east) == (0.0, 0.0)
    assert own.heading_deg == 2.0  # the heading, not the cog
    assert own.surge == pytest.approx(10.0 * KNOT)
    ref = scenario.reference
    assert ref.type == "waypoints"
    assert ref.speed == pytest.approx(10.0 * KNOT)
    assert ref.waypoints[1] == pytest.approx(_ned(60.05, 5.0), abs=1e-6)
    assert ref.waypoints[2] == pytest.approx(_ned(60.05, 5.05), abs=1e-6)
    ferry, coaster = scenario.targets
    assert ferry.id == "ferry" and ferry.length == 60.0 and ferry.beam == 12.0
    assert ferry.waypoints is not None and ferry.speed == pytest.approx(8.0 * KNOT)
    assert ferry.waypoints[0] == pytest.approx(_ned(60.03, 5.0), abs=1e-6)
    assert ferry.waypoints[1][0] < 0.0  # heads south past own start
    assert coaster.waypoints is None
    assert coaster.course_deg == 270.0 and coaster.speed == pytest.approx(6.0 * KNOT)
    assert [coaster.north, coaster.east] == pytest.approx(_ned(60.01, 5.04), abs=1e-6)
    assert scenario.collision is not None and scenario.collision.domain == "circle"
    assert scenario.scenario.name == "head_on_two_targets"
    # default duration: the latest constant-velocity TCPA plus 300 s
    assert 300.0 <= scenario.scenario.duration < 1500.0


def test_legacy_static_layout_and_straight_reference() -> None:
    opts = ImportOptions(name="legacy", domain="ellipse", duration=600.0)
    data = traffic_situation_to_data(read_traffic_situation(
        DATA / "legacy_static_no_waypoints.json"), opts)
    own = data["own_ship"]
    assert own["initial"]["heading_deg"] == 90.0  # falls back to the cog
    route = data["reference"]["waypoints"]
    assert route[0] == [0.0, 0.0]
    assert route[1][0] == pytest.approx(0.0, abs=1e-9) and route[1][1] > 3000.0  # due east
    slow, anchored = data["targets"]
    assert slow["id"] == "7" and slow["length"] == 25.0 and slow["beam"] == 7.0
    assert slow["course_deg"] == 90.0 and slow["east"] > 900.0
    assert anchored["id"] == "anchored" and anchored["speed"] == 0.0  # no motion, no path
    assert own["domain"] == {"semi_major": 96.0, "semi_minor": 13.5}
    assert data["scenario"]["duration"] == 600.0


def test_errors_name_the_field() -> None:
    with pytest.raises(ConfigError) as missing:
        load_traffic_situation(DATA / "missing_target_sog.json")
    assert missing.value.field == "targetShips.0.initial.sog"
    assert "missing" in missing.value.problem
    with pytest.raises(ConfigError) as lat:
        read_traffic_situation(DATA / "bad_latitude.json")
    assert lat.value.field == "ownShip.initial.position.lat"
    with pytest.raises(ConfigError) as stopped:
        load_traffic_situation(DATA / "own_ship_stopped.json")
    assert stopped.value.field == "ownShip.initial.sog"
    with pytest.raises(ConfigError) as no_own:
        parse_traffic_situation({"targetShips": []})
    assert no_own.value.field == "ownShip"


def test_invalid_json_is_a_config_error(tmp_path: Path) -> None:
    bad = tmp_path / "broken.json"
    bad.write_text("{ not json")
    with pytest.raises(ConfigError, match="not valid JSON"):
        read_traffic_situation(bad)
    good = json.loads((DATA / "head_on_two_targets.json").read_text())
    good["targetShips"][0]["initial"]["cog"] = "north"
    with pytest.raises(ConfigError) as cog:
        parse_traffic_situation(good)
    assert cog.value.field == "targetShips.0.initial.cog"
