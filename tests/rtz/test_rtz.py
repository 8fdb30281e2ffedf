"""RTZ routes (IEC 61174): read, write, read gives the same route; what is written
validates against the shipped RTZ 1.1 schema; bad files are one error line naming the
file and the element; an RTZ route in a scenario."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xmlschema

from cli_checks import error_line
from vesselmpc.cli import main
from vesselmpc.errors import ConfigError
from vesselmpc.rtz.route import KNOT, NM, parse_rtz, read_rtz, schema_path, write_rtz
from vesselmpc.scenario.loader import load_scenario

ROUTE = """<?xml version="1.0" encoding="UTF-8"?>
<route xmlns="http://www.cirm.org/RTZ/1/1" version="1.1">
  <routeInfo routeName="test route" vesselName="TEST" vesselMMSI="257900000"/>
  <waypoints>
    <waypoint id="1" name="A"><position lat="58.76" lon="10.49"/></waypoint>
    <waypoint id="2" name="B" radius="0.25">
      <position lat="58.78" lon="10.5123456"/>
      <leg portsideXTD="0.1" starboardXTD="0.2" speedMin="4" speedMax="12.5"
           geometryType="Loxodrome"/>
    </waypoint>
    <waypoint id="3"><position lat="58.8" lon="10.52"/>
      <leg portsideXTD="0.15" starboardXTD="0.15" speedMax="12.5"/></waypoint>
  </waypoints>
  <schedules><schedule id="1"><calculated>
    <scheduleElement waypointId="2" eta="2024-05-06T13:00:00Z" speed="10"/>
    <scheduleElement waypointId="3" eta="2024-05-06T13:10:30Z" speed="10"/>
  </calculated></schedule></schedules>
</route>
"""


def test_reading_gives_si_units_and_the_legs_limits() -> None:
    route = parse_rtz(ROUTE)
    assert route.name == "test route" and route.vessel_mmsi == 257900000
    a, b, c = route.waypoints
    assert (b.lat_deg, b.lon_deg) == (58.78, 10.5123456)
    assert b.radius == pytest.approx(0.25 * NM)
    assert (b.portside_xtd, b.starboard_xtd) == pytest.approx((0.1 * NM, 0.2 * NM))
    assert (b.speed_min, b.speed_max) == pytest.approx((4 * KNOT, 12.5 * KNOT))
    assert b.speed == pytest.approx(10 * KNOT) and b.geometry == "Loxodrome"
    assert c.eta is not None and b.eta is not None and c.eta - b.eta == 630.0
    assert a.portside_xtd is None
    assert route.planned_speed() == pytest.approx(10 * KNOT)


def test_read_write_read_gives_the_same_route_and_validates(tmp_path: Path) -> None:
    first = parse_rtz(ROUTE)
    out = write_rtz(first, tmp_path / "out.rtz")
    xmlschema.XMLSchema(str(schema_path())).validate(str(out))  # raises if invalid
    assert read_rtz(out) == first


@pytest.mark.parametrize(("edit", "element"), [
    (('lat="58.78"', 'lat="98.78"'), "/route/waypoints/waypoint[2]/position"),
    (('portsideXTD="0.1"', 'portsideXTD="12"'), "/route/waypoints/waypoint[2]/leg"),
    (('<waypoint id="3">', '<waypoint>'), "/route/waypoints/waypoint[3]"),
])
def test_a_file_against_the_schema_is_one_error_naming_file_and_element(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: tuple[str, str],
        element: str) -> None:
    bad = tmp_path / "bad.rtz"
    bad.write_text(ROUTE.replace(*edit))
    assert main(["route", "info", str(bad)]) == 2
    line = error_line(capsys)
    assert str(bad) in line and element in line


def test_duplicate_ids_and_different_speeds_are_refused() -> None:
    with pytest.raises(ConfigError, match="unique"):
        parse_rtz(ROUTE.replace('<waypoint id="3">', '<waypoint id="2">'))
    with pytest.raises(ConfigError, match="different planned speeds"):
        parse_rtz(ROUTE.replace('speed="10"/>\n  </calculated>',
                                'speed="11"/>\n  </calculated>')).planned_speed()


def test_route_info_json_is_one_document(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "r.rtz"
    path.write_text(ROUTE)
    assert main(["route", "info", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["waypoints"] == 3
    assert info["points"][1]["leg"]["starboard_xtd_nm"] == pytest.approx(0.2)
    assert info["points"][1]["leg"]["planned_speed_kn"] == pytest.approx(10.0)


def _rtz_scenario(folder: Path, duration: float, more: str = "") -> Path:
    """A scenario whose route is :data:`ROUTE` (``more``: further reference keys)."""
    (folder / "r.rtz").write_text(ROUTE)
    scenario = folder / "s.toml"
    scenario.write_text(f'[scenario]\nname = "s"\nduration = {duration}\n'
                        f'[reference]\ntype = "waypoints"\nrtz = "r.rtz"\n{more}')
    return scenario


def test_a_scenario_takes_its_route_from_an_rtz_file(tmp_path: Path) -> None:
    s = load_scenario(_rtz_scenario(tmp_path, 10.0))
    assert s.origin is not None and (s.origin.lat_deg, s.origin.lon_deg) == (58.76, 10.49)
    assert s.reference.type == "waypoints"
    np.testing.assert_allclose(s.reference.waypoints[0], [0.0, 0.0], atol=1e-6)
    assert s.reference.waypoints[2][0] == pytest.approx(4455.0, abs=10.0)  # 0.04 deg N
    assert s.reference.speed == pytest.approx(10 * KNOT)
    assert s.reference.xtd_m == [pytest.approx((0.1 * NM, 0.2 * NM)),
                                 pytest.approx((0.15 * NM, 0.15 * NM))]


def test_a_scenario_with_an_rtz_route_and_waypoints_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = _rtz_scenario(tmp_path, 10.0, "waypoints = [[0, 0], [1, 1]]\n")
    assert main(["run", str(scenario), "--json"]) == 2
    assert "reference.waypoints" in error_line(capsys)


def test_route_write_carries_the_cross_track_limits_and_reads_back(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = _rtz_scenario(tmp_path, 60.0)
    run, out = tmp_path / "run", tmp_path / "planned.rtz"
    assert main(["run", str(scenario), "--out", str(run), "--no-plots", "--json"]) == 0
    capsys.readouterr()
    assert main(["route", "write", str(run), "--out", str(out)]) == 0
    written = read_rtz(out)
    legs = written.waypoints[1:]
    assert legs and all((w.portside_xtd, w.starboard_xtd)
                        == pytest.approx((0.1 * NM, 0.2 * NM)) for w in legs)  # leg 1's
    again = tmp_path / "again.rtz"
    write_rtz(written, again)
    assert read_rtz(again) == written  # read, write, read: the same, limits and all
    capsys.readouterr()
    assert main(["route", "info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["points"][1]["leg"]["portside_xtd_nm"] == pytest.approx(0.1)
    assert info["points"][1]["leg"]["starboard_xtd_nm"] == pytest.approx(0.2)
