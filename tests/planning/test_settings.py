"""Planning settings that are scenario sections (the planner's cost weights, the robust
margin, the target motion): one definition of defaults and bounds for the file and the code."""

from __future__ import annotations

import dataclasses

import pytest

from same_bound import refused_alike
from vesselmpc.paths import resolve_scenario
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.settings import CostWeights, PlannerSettings
from vesselmpc.planning.target_motion import TargetMotionSettings
from vesselmpc.scenario.collision import PlannerConfig
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.planning_setup import planner_settings


def test_the_scenario_section_is_the_runtime_weights_with_its_defaults() -> None:
    scenario = load_scenario(resolve_scenario("headon_circle"),
                             overrides=["collision.planner.weights.clearance=75.0"])
    assert scenario.collision is not None
    weights = scenario.collision.planner.weights
    assert isinstance(weights, CostWeights)
    assert weights == dataclasses.replace(CostWeights(), clearance=75.0)


@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_a_negative_weight_is_refused_in_code_and_in_a_file(value: float) -> None:
    refused_alike(lambda: CostWeights(stand_on=value), "collision.planner.weights.stand_on",
                  value)


@pytest.mark.parametrize("name", ["position_std", "confidence", "max_margin"])
def test_a_negative_robust_margin_setting_is_refused_alike(name: str) -> None:
    refused_alike(lambda: RobustMargin(**{name: -0.5}), f"collision.robust.{name}",  # type: ignore[arg-type]
                  -0.5)


def test_the_target_motion_section_reaches_the_planner() -> None:
    """``[collision.planner.target_motion]`` is the runtime settings of the planner's
    target prediction (turn constants in degrees in the file, radians in the code)."""
    scenario = load_scenario(resolve_scenario("headon_circle"), overrides=[
        "collision.planner.target_motion.turn_angle_deg=20.0",
        "collision.planner.target_motion.turn_fractions=[0.0]"])
    assert scenario.collision is not None
    motion = planner_settings(scenario.collision.planner).target_motion
    assert motion == TargetMotionSettings(turn_angle_deg=20.0, turn_fractions=(0.0,))
    assert motion.turn_angle == pytest.approx(0.349065850398866)


@pytest.mark.parametrize(("name", "value"), [("turn_angle_deg", -1.0),
                                             ("turn_rate_threshold_deg_s", 0.0),
                                             ("window", 0.0)])
def test_a_bad_target_motion_setting_is_refused_alike(name: str, value: float) -> None:
    refused_alike(lambda: TargetMotionSettings(**{name: value}),  # type: ignore[arg-type]
                  f"collision.planner.target_motion.{name}", value)


def test_the_planner_section_defaults_are_the_runtime_defaults() -> None:
    """``[collision.planner]`` (degrees) builds :class:`PlannerSettings` (radians): an
    empty section gives the code's defaults, field by field (none drifts apart)."""
    built, code = planner_settings(PlannerConfig()), PlannerSettings()
    for f in dataclasses.fields(PlannerSettings):
        assert getattr(built, f.name) == pytest.approx(getattr(code, f.name)), f.name


def test_an_offset_in_degrees_given_in_code_points_to_its_deg_field() -> None:
    from vesselmpc.errors import ConfigError

    with pytest.raises(ConfigError) as err:
        PlannerSettings(min_give_way_offset=30.0)
    assert str(err.value) == ("collision.planner.min_give_way_offset: 30 rad is outside ±2π: "
                              "radians here; did you mean collision.planner."
                              "min_give_way_offset_deg = 30?")
