"""A target first seen during a run (``ScenarioPlanner.add_target``) is planned for as
if it had been known from the start."""

import math

import numpy as np
import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.route import Route

U = 5.0
OWN = np.array([0.0, 0.0, 0.0, U, 0.0, 0.0])


def planner(targets: list[PlannerTarget], ellipse: bool = False) -> ScenarioPlanner:
    return ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U, targets,
                           own_radius=None if ellipse else 40.0,
                           own_axes=(60.0, 30.0) if ellipse else None, safety_distance=20.0)


def head_on(t: float) -> list[float]:
    """A target on the reciprocal course, met at 5 m/s each at (2500, 0) after 250 s."""
    return [5000.0 - U * t, 0.0, -U, 0.0, math.pi]


def test_added_target_plans_as_a_declared_one() -> None:
    known = planner([PlannerTarget("T1", radius=40.0)])
    added = planner([])
    added.add_target(PlannerTarget("T1", radius=40.0))
    for k in range(40):
        t = 5.0 * k
        rows = np.array([head_on(t)])
        a, b = known.plan(t, OWN, rows), added.plan(t, OWN, rows)
        assert (a.course_offset, a.speed_factor, a.situations, a.engaged) == \
            (b.course_offset, b.speed_factor, b.situations, b.engaged)
        np.testing.assert_array_equal(a.trajectory.north, b.trajectory.north)
    assert added.history() == known.history()
    assert added.history()["T1"][-1][1] == "head_on"


def test_a_target_added_later_joins_the_rows() -> None:
    p = planner([PlannerTarget("T1", radius=40.0)])
    p.plan(0.0, OWN, np.array([head_on(0.0)]))
    p.add_target(PlannerTarget("T2", radius=30.0))
    d = p.plan(5.0, OWN, np.array([head_on(5.0), [-3000.0, 3000.0, 0.0, 0.0, 0.0]]))
    assert set(d.situations) == {"T1", "T2"}
    with pytest.raises(ConfigError, match="expected 2 target rows"):
        p.plan(10.0, OWN, np.array([head_on(10.0)]))


def test_added_target_checks() -> None:
    p = planner([PlannerTarget("T1", radius=40.0)])
    with pytest.raises(ConfigError, match=r"targets\.T1: is known"):
        p.add_target(PlannerTarget("T1", radius=40.0))
    with pytest.raises(ConfigError, match=r"targets\.T2\.domain\.radius"):
        p.add_target(PlannerTarget("T2", semi_major=60.0, semi_minor=30.0))
    e = planner([], ellipse=True)
    with pytest.raises(ConfigError, match=r"targets\.T3\.domain\.semi_major"):
        e.add_target(PlannerTarget("T3", radius=40.0))
    e.add_target(PlannerTarget("T3", semi_major=60.0, semi_minor=30.0))
    assert e.domains.axes.shape == (1, 2)
