"""Scenario files with positions in lat/lon: conversion by the project's geodesy
(pymap3d's geodetic2ned), errors naming the field, and the shipped example."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pymap3d
import pytest

from vesselmpc.cli import main
from vesselmpc.errors import ConfigError
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_raw, load_scenario, validate_scenario
from vesselmpc.sim import runner

LAT0, LON0 = 58.7634, 10.4907
EXAMPLE = resolve_scenario("geodetic_crossing")


def _ned(lat: float, lon: float) -> list[float]:
    n, e, _ = pymap3d.geodetic2ned(lat, lon, 0.0, LAT0, LON0, 0.0)
    return [float(n), float(e)]


def _raw() -> dict[str, Any]:
    return copy.deepcopy(load_raw(EXAMPLE))


def test_example_positions_are_the_geodesy_librarys_ned() -> None:
    raw = load_raw(EXAMPLE)
    scenario = load_scenario(EXAMPLE)
    assert scenario.origin is not None and (scenario.origin.lat_deg,
                                            scenario.origin.lon_deg) == (LAT0, LON0)
    own = scenario.own_ship.initial
    assert [own.north, own.east] == pytest.approx([0.0, 0.0], abs=1e-6)
    for given, target in zip(raw["targets"], scenario.targets, strict=True):
        assert [target.north, target.east] == pytest.approx(
            _ned(given["lat_deg"], given["lon_deg"]), abs=1e-6)
    expected = [_ned(lat, lon) for lat, lon in raw["reference"]["waypoints_deg"]]
    assert np.allclose(scenario.reference.waypoints, expected, atol=1e-6)
    # the ferry starts 2.0 km north, 2.0 km east: a crossing from starboard
    assert scenario.targets[0].north == pytest.approx(2005.6, abs=0.1)
    assert scenario.targets[0].east == pytest.approx(2001.2, abs=0.1)


def test_a_metric_copy_is_the_same_scenario_and_a_dump_validates_again() -> None:
    geodetic = load_scenario(EXAMPLE)
    raw = _raw()
    for node in (raw["own_ship"]["initial"], *raw["targets"]):
        node["north"], node["east"] = _ned(node.pop("lat_deg"), node.pop("lon_deg"))
    raw["reference"]["waypoints"] = [_ned(*p) for p in raw["reference"].pop("waypoints_deg")]
    metric = validate_scenario(raw)
    assert np.allclose([(t.north, t.east) for t in metric.targets],
                       [(t.north, t.east) for t in geodetic.targets], atol=1e-9, rtol=0.0)
    assert metric.reference.waypoints == geodetic.reference.waypoints
    again = validate_scenario(geodetic.model_dump(mode="json"))
    assert again == geodetic


def test_the_link_codes_around_the_scenario_origin() -> None:
    scenario = load_scenario(EXAMPLE, ["target_link.enabled=true"])
    assert scenario.frame().lat0_deg == LAT0 and scenario.frame().lon0_deg == LON0
    with pytest.raises(ConfigError, match=r"target_link\.origin_lat_deg"):
        load_scenario(EXAMPLE, ["target_link.origin_lat_deg=60.0"])


@pytest.mark.parametrize(("edit", "field", "problem"), [
    (lambda r: r.pop("origin"), "own_ship.initial.lat_deg", r"needs the scenario's \[origin\]"),
    (lambda r: r["origin"].pop("lon_deg"), "origin.lon_deg", "required field is missing"),
    (lambda r: r["origin"].update(lat_deg=88.0), "origin.lat_deg", r"\[-85, 85\]"),
    (lambda r: r["own_ship"]["initial"].update(lat_deg=95.0), "own_ship.initial.lat_deg",
     r"\[-90, 90\]"),
    (lambda r: r["targets"][1].update(lon_deg="10.5E"), "targets.1.lon_deg",
     "must be a number of degrees"),
    (lambda r: r["targets"][0].pop("lon_deg"), "targets.0.lon_deg", "needs both"),
    (lambda r: r["targets"][0].update(north=2000.0), "targets.0.north", "disagrees"),
    (lambda r: r["targets"][0].update(lat_deg=59.9), "targets.0.lat_deg", "km from"),
    (lambda r: r["reference"]["waypoints_deg"].__setitem__(1, [58.79]),
     "reference.waypoints_deg.1", r"\[lat_deg, lon_deg\] pair"),
    (lambda r: r["reference"].update(waypoints=[[0.0, 0.0], [1.0, 1.0]]),
     "reference.waypoints", "disagrees with waypoints_deg"),
])
def test_bad_geodetic_values_name_their_field(edit: Any, field: str, problem: str) -> None:
    raw = _raw()
    edit(raw)
    with pytest.raises(ConfigError, match=problem) as caught:
        validate_scenario(raw, source="geo.toml")
    assert caught.value.field == field
    assert "geo.toml" in str(caught.value)


def test_cli_prints_one_error_line_naming_file_and_field(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(runner, "run_scenario", lambda *a, **k: pytest.fail("simulated"))
    text = EXAMPLE.read_text().replace("lat_deg = 58.8174", "lat_deg = 158.8174")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: targets.1.lat_deg: ")
    assert str(bad) in err[0] and "Traceback" not in err[0]
