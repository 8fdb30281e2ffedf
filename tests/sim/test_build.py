"""The scenario wiring: settings reach every ship built from one scenario."""

from __future__ import annotations

import math

import pytest

from vesselmpc.colav.colregs import Situation
from vesselmpc.colav.domains import Domain, DomainShape
from vesselmpc.colav.track import TargetTrack
from vesselmpc.errors import ConfigError
from vesselmpc.paths import scenario_dir
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.build import build_collision_avoidance, build_description, build_targets
from vesselmpc.sim.controlled_target import ControlledTarget

COLREGS = ["collision.colregs.risk_distance=1234.0", "collision.colregs.risk_time=321.0",
           "collision.colregs.head_on_sector_deg=7.0", "collision.colregs.overtaking_side=port",
           "collision.colregs.stand_on_action_time=99.0"]


def test_nmpc_targets_get_the_scenarios_colregs_settings() -> None:
    """An avoiding NMPC target reads [collision.colregs] as the own ship does (it used
    to get the defaults)."""
    scenario = load_scenario(scenario_dir() / "headon_circle.toml",
                             [*COLREGS, "targets.0.controller=nmpc", "targets.0.avoid=true",
                              "targets.0.domain.radius=30.0"])
    own = build_collision_avoidance(scenario, build_description(scenario))
    (target,) = build_targets(scenario, backend="ipopt")
    assert isinstance(target, ControlledTarget)
    planner = target.controller.planner
    assert own is not None and planner is not None
    for cfg in (own.colregs, planner.colregs):  # type: ignore[attr-defined]
        assert cfg.dcpa_threshold == 1234.0 and cfg.tcpa_horizon == 321.0
        assert cfg.ahead_tolerance == pytest.approx(math.radians(7.0))
        assert cfg.overtaking_side == "port" and cfg.stand_on_action_time == 99.0
    # each ship plans with its own domain, the other's is the target's
    assert own.own_domain == Domain.circle(40.0)
    assert planner.own_domain == Domain.circle(30.0)  # type: ignore[attr-defined]
    assert target.domain == Domain.circle(30.0)


def test_planned_mode_slots_share_the_planners_turn_estimate() -> None:
    """In planned mode the NMPC's slots predict a turning target with the planner's
    ``[collision.planner.target_motion]`` (same settings, so the same estimate from the
    same reports); in source mode, and with ``in_slots = false``, constant velocity."""
    path = scenario_dir() / "headon_circle.toml"
    planned = load_scenario(path, ["collision.mode=planned",
                                   "collision.planner.target_motion.turn_duration=45.0"])
    own = build_collision_avoidance(planned, build_description(planned))
    assert own is not None and own.target_motion is not None
    assert own.target_motion == planned.collision.planner.target_motion  # type: ignore[union-attr]
    assert own.target_motion.turn_duration == 45.0
    for overrides in (["collision.mode=source"],
                      ["collision.mode=planned", "collision.planner.target_motion.in_slots=false"]):
        other = load_scenario(path, overrides)
        slots = build_collision_avoidance(other, build_description(other))
        assert slots is not None and slots.target_motion is None


def test_domains_follow_the_collision_shape() -> None:
    scenario = load_scenario(scenario_dir() / "headon_ellipse.toml")
    (target,) = build_targets(scenario, backend="ipopt")
    assert target.domain is not None and target.domain.shape is DomainShape.ELLIPSE
    assert target.domain.axes == (96.0, 13.5)
    off = load_scenario(scenario_dir() / "headon_ellipse.toml", ["collision.enabled=false"])
    (plain,) = build_targets(off, backend="ipopt")
    assert plain.domain is None


def test_bad_domain_sizes_are_errors_not_circles() -> None:
    """A target whose domain lacks the sizes of the run's shape is an error at load time
    naming the field (no fallback to some other size)."""
    with pytest.raises(ConfigError) as err:
        load_scenario(scenario_dir() / "headon_circle.toml",
                      ["collision.domain=ellipse", "own_ship.domain.semi_major=96.0",
                       "own_ship.domain.semi_minor=13.5", "targets.0.domain.radius=40.0"])
    assert err.value.field == "targets.0.domain.semi_major"
    with pytest.raises(ConfigError) as err:
        load_scenario(scenario_dir() / "headon_circle.toml", ["collision.domain=ellipse"])
    assert err.value.field == "own_ship.domain.semi_major"


def test_controlled_target_hands_the_own_ship_to_its_planner() -> None:
    scenario = load_scenario(scenario_dir() / "headon_circle.toml",
                             ["targets.0.controller=nmpc", "targets.0.avoid=true",
                              "controller.horizon.steps=10", "controller.warmup_iterations=1"])
    (target,) = build_targets(scenario, backend="ipopt")
    assert isinstance(target, ControlledTarget)
    # own ship 1.9 km away on the reciprocal course: a head-on encounter for the target
    own_state = [5000.0, 5000.0, math.radians(45.0), 5.58, 0.0, 0.0]
    own = TargetTrack.from_vessel_state("own ship", own_state, 32.0, 9.0, Domain.circle(40.0))
    start = target.kinematics(0.0)[0]
    target.step(0.0, own, 5.0)
    planner = target.controller.planner
    assert planner is not None
    assert planner.state.situations == [Situation.HEAD_ON]  # type: ignore[attr-defined]
    moved = target.kinematics(5.0)[0]
    course = math.radians(225.0)  # the target sails its course at about 5.58 m/s
    along = (moved[0] - start[0]) * math.cos(course) + (moved[1] - start[1]) * math.sin(course)
    assert along == pytest.approx(5.0 * 5.58, rel=0.05)
    assert target.track(5.0).domain == Domain.circle(40.0)


@pytest.mark.acados
def test_a_bad_qp_tolerance_is_refused_before_any_build() -> None:
    from vesselmpc.control.backends import make_backend

    scenario = load_scenario(scenario_dir() / "multi_target.toml")
    with pytest.raises(ConfigError, match=r"backend\.qp_tol"):
        make_backend("acados", build_description(scenario), qp_tol=-1.0)
