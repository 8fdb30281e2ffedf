"""Chart input errors at the command line: one ``error:`` line naming the file, the
field and the problem, exit 2, before any simulation (issue 15): an invalid polygon, a
route through land, an unreachable goal, a chart campaign lane through land."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from chart_specs import CHART_SCENARIO, CLEAR
from cli_checks import error_line
from vesselmpc.cli import main
from vesselmpc.sim import runner

CAMPAIGN = """
[campaign]
name = "lanes"
seed = 1
runs = 1
duration = 600.0

[generator]
tcpa = [200.0, 400.0]
post_cpa = 150.0

[generator.waters]
lanes = [{ north = 500.0, east = 900.0, heading_deg = 0.0 },
         { north = 4500.0, east = 500.0, heading_deg = 90.0 }]

[generator.waters.chart]
files = ["fjord_approach"]
draught_m = 5.0
"""


@pytest.fixture(autouse=True)
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if a simulation starts (input errors must come first)."""
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the simulation started before the input was checked")

    monkeypatch.setattr(runner, "run_scenario", refuse)


def run(tmp_path: Path, text: str, capsys: pytest.CaptureFixture[str]) -> str:
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["run", str(path)]) == 2
    line = error_line(capsys)
    assert str(path) in line
    return line


def test_invalid_polygon(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = CHART_SCENARIO.format(waypoints="[[500, 500], [600, 500]]", safety=20.0) + """
[[chart.obstacles]]
name = "Bow tie"
kind = "island"
points = [[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]
"""
    line = run(tmp_path, text, capsys)
    assert "chart.obstacles.0.points" in line
    assert "obstacle 'Bow tie': invalid polygon: Self-intersection" in line


def test_unclosed_ring(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = CHART_SCENARIO.format(waypoints="[[500, 500], [600, 500]]", safety=20.0) + """
[[chart.obstacles]]
name = "Reef"
kind = "shoal"
depth_m = 2.0
points = [[0, 0], [0, 10], [10, 10], [10, 0]]
"""
    line = run(tmp_path, text, capsys)
    assert "chart.obstacles.0.points" in line and "ring 0 is not closed" in line


def test_route_through_land(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route = "[[500, 500], [4500, 1000], [4500, 3000]]"
    line = run(tmp_path, CHART_SCENARIO.format(waypoints=route, safety=20.0), capsys)
    assert "reference.waypoints" in line
    assert "route leg 2 (waypoint 2 -> 3) crosses 'Holmen island'" in line


def test_unreachable_goal(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Straumen is 350 m wide: with 200 m of safety distance either side it is closed
    line = run(tmp_path, CHART_SCENARIO.format(waypoints=CLEAR, safety=200.0), capsys)
    assert "reference.waypoints" in line and "cannot be reached" in line


def test_campaign_lane_through_land(tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    line = error_line(capsys)
    # lane 1 runs east along north 4500 m into Holmen island
    assert line.startswith("error: generator.waters.lanes.1: route leg 1")
    assert "crosses 'Holmen island'" in line and str(path) in line
