"""The ``[chart]`` section at load time: bad polygons, routes through land and goals that
cannot be reached are errors naming the field; the OCP gets the obstacle slots."""

from pathlib import Path

import numpy as np
import pytest

from chart_specs import CHART_SCENARIO, CLEAR
from vesselmpc.errors import ConfigError
from vesselmpc.scenario.chart import scenario_field
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.build import build_description


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_clear_route_loads_and_the_ocp_has_obstacle_slots(tmp_path: Path) -> None:
    scenario = load_scenario(write(tmp_path, CHART_SCENARIO.format(waypoints=CLEAR, safety=50.0)))
    desc = build_description(scenario)
    assert desc.collision is not None and desc.collision.obstacle_slots == 4
    lay = desc.layout
    assert lay.OBSTACLES.stop - lay.OBSTACLES.start == 16
    assert (lay.PREVIOUS_OBSTACLES.start, lay.PREVIOUS_OBSTACLES.stop) == (
        lay.OBSTACLES.stop, lay.OBSTACLES.stop + 16)
    assert lay.size == lay.PREVIOUS_OBSTACLES.stop + (2 if lay.input_rates else 0)
    field = scenario_field(scenario)
    assert field is not None and "Holmen island" in [o.name for o in field.hazards]


def test_route_through_land_names_the_leg(tmp_path: Path) -> None:
    # leg 2 runs east at north 4500 straight through Holmen island (north 4016..5211)
    route = "[[500, 500], [4500, 1000], [4500, 3000]]"
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, CHART_SCENARIO.format(waypoints=route, safety=20.0)))
    assert err.value.field == "reference.waypoints"
    assert "route leg 2 (waypoint 2 -> 3) crosses 'Holmen island'" in err.value.problem


def test_unreachable_goal_is_an_error(tmp_path: Path) -> None:
    # Straumen is 350 m wide: with 200 m either side the harbour cannot be reached
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, CHART_SCENARIO.format(waypoints=CLEAR, safety=200.0)))
    assert err.value.field == "reference.waypoints"
    assert "cannot be reached" in err.value.problem


def test_invalid_inline_polygon_names_the_obstacle(tmp_path: Path) -> None:
    text = CHART_SCENARIO.format(waypoints="[[500, 500], [600, 500]]", safety=20.0) + """
[[chart.obstacles]]
name = "Bow tie"
kind = "island"
points = [[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]
"""
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, text))
    assert err.value.field == "chart.obstacles.0.points"
    assert "Bow tie" in err.value.problem and "invalid polygon" in err.value.problem


def test_chart_file_next_to_the_scenario_is_pinned(tmp_path: Path) -> None:
    from vesselmpc.paths import resolve_chart
    (tmp_path / "mine.geojson").write_text(resolve_chart("fjord_approach").read_text())
    text = CHART_SCENARIO.format(waypoints=CLEAR, safety=20.0).replace('"fjord_approach"',
                                                            '"mine.geojson"')
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.chart is not None
    assert Path(scenario.chart.files[0]) == (tmp_path / "mine.geojson").resolve()


def test_chart_needs_the_collision_layer(tmp_path: Path) -> None:
    text = CHART_SCENARIO.format(waypoints=CLEAR, safety=20.0).replace(
        '[collision]\ndomain = "circle"\n', "")
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, text))
    assert err.value.field == "chart"


def test_obstacle_rows_at_the_node_with_the_previous_planes() -> None:
    """Each slot's row appears at the node twice (this stage's plane and the previous
    stage's, which closes the previous interval), at every stage, terminal included,
    and not at the check points; all are hard."""
    from vesselmpc.control.ocp import CollisionSettings
    from vesselmpc.control.problem import RowKind, SymbolicOcp
    from vesselmpc.scenario.loader import validate_scenario

    scenario = validate_scenario({"scenario": {"name": "x", "duration": 10.0},
                                  "reference": {"type": "virtual_vessel"}})
    base = build_description(scenario)
    from dataclasses import replace
    desc = replace(base, collision=CollisionSettings(check_points=2, obstacle_slots=3))
    sym = SymbolicOcp(desc)
    path = [k for k in sym.path.kinds if k is RowKind.OBSTACLE]
    term = [k for k in sym.terminal.kinds if k is RowKind.OBSTACLE]
    assert len(path) == 3 * 2 and len(term) == 3 * 2
    assert np.all(sym.path.hard_mask()[[i for i, k in enumerate(sym.path.kinds)
                                        if k is RowKind.OBSTACLE]])
    # a plane n = (1, 0), c = 100 (north >= 100 + margin): violated at north 0
    lay = desc.layout
    p = np.zeros(lay.size)
    p[lay.NODE_CHECK] = 1.0
    p[lay.obstacle(0)] = [1.0, 0.0, 100.0, 1.0]
    f = sym.function("terminal")
    x = np.zeros(desc.n_solver_states)
    rows = np.array(f(x, p)).ravel()
    idx = [i for i, k in enumerate(sym.terminal.kinds) if k is RowKind.OBSTACLE]
    assert rows[idx[0]] < 0 and rows[idx[1]] == pytest.approx(1.0)
    x[0] = 200.0
    assert np.array(f(x, p)).ravel()[idx[0]] > 0
    # the previous stage's plane binds at this node too
    p[lay.previous_obstacle(0)] = [1.0, 0.0, 300.0, 1.0]
    assert np.array(f(x, p)).ravel()[idx[1]] < 0
    x[0] = 400.0
    assert np.array(f(x, p)).ravel()[idx[1]] > 0


def test_last_resort_near_land_stops_unless_the_scenario_says(tmp_path: Path) -> None:
    """With a chart the defined safe action is to stop along the current heading (holding
    the course at reduced speed may run aground); a mode the scenario sets is kept."""
    from vesselmpc.guidance.base import Reference
    from vesselmpc.sim.build import build_controller, build_reference

    text = CHART_SCENARIO.format(waypoints=CLEAR, safety=20.0)
    for extra, mode in (("", "stop"), ('\n[controller.safe_action]\nmode = "hold_course"\n',
                                      "hold_course")):
        scenario = load_scenario(write(tmp_path, text + extra))
        desc = build_description(scenario)
        reference: Reference = build_reference(scenario)
        controller = build_controller(scenario, desc, "ipopt", reference, None, None)
        assert controller.safe_action.mode == mode
