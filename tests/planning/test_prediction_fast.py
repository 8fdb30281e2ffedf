"""The fast behaviour prediction gives the numbers of the step-at-a-time one.

:func:`vesselmpc.planning.prediction.simulate` steps the held motion once per distinct
command, finds every return step in one go and steps only the returns (a few of them
in Python floats); the oracle is the prediction as it was before
(``prediction_reference.py``, every behaviour one step at a time). Every output must
be equal to the last bit, for the planner's behaviour set and random ones, with and
without targets, floors, exempt behaviours, the astern rule and routes of several legs.
The planner around it (the nominal behaviour predicted alone, the geometry of each
distinct path computed once) must take the same decisions as with the oracle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from prediction_reference import simulate as reference

from vesselmpc.planning import geometry_memo
from vesselmpc.planning import planner as planner_module
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.predicted_paths import OwnStart, Prediction
from vesselmpc.planning.prediction import simulate
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

U = 5.0
ROUTES = {
    "one leg": Route([[0.0, 0.0], [30000.0, 4000.0]]),
    "three legs": Route([[0.0, 0.0], [3000.0, 0.0], [5000.0, 2500.0], [9000.0, 2500.0]]),
}


def _behaviours(s: PlannerSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The planner's grid of offsets x factors plus the parallel track."""
    grid = [(o, f) for f in s.speed_factors for o in s.course_offsets] + [(0.0, 1.0)]
    offsets = np.array([g[0] for g in grid])
    factors = np.array([g[1] for g in grid])
    nominal = np.arange(offsets.size) == int(np.flatnonzero((offsets == 0.0)
                                                            & (factors == 1.0))[0])
    return offsets, factors, nominal


def _case(rng: np.random.Generator, route: Route, s: PlannerSettings,
          n_k: int) -> dict[str, Any]:
    """Own ship near the route and ``n_k`` constant-velocity targets around it."""
    t = np.arange(s.steps + 1) * s.time_step
    start = OwnStart(float(rng.uniform(-500.0, 2500.0)), float(rng.uniform(-800.0, 800.0)),
                     float(rng.uniform(-1.0, 1.5)), float(rng.uniform(0.0, 7.0)))
    pos = np.empty((n_k, t.size, 2))
    vel = np.empty((n_k, 2))
    for k in range(n_k):
        course = rng.uniform(-math.pi, math.pi)
        speed = rng.uniform(0.0, 7.0)
        vel[k] = speed * np.array([math.cos(course), math.sin(course)])
        p0 = np.array([start.north, start.east]) + rng.uniform(-3000.0, 3000.0, 2)
        pos[k] = p0 + t[:, None] * vel[k]
    return {"start": start, "target_position": pos, "target_velocity": vel,
            "release_distance": rng.uniform(150.0, 600.0, n_k)}


def _assert_same(a: Prediction, b: Prediction) -> None:
    for name in ("t", "position", "course", "speed", "rate", "clear_step"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert np.array_equal(x, y), f"{name}: max |diff| {np.max(np.abs(x - y))}"


@pytest.mark.parametrize("route_name", sorted(ROUTES))
def test_fast_prediction_gives_the_reference_numbers(route_name: str) -> None:
    """Random starts, targets (0 to 4), floors (none, one, one per hypothesis, two),
    exempt behaviours and the astern rule, with the planner's behaviours and random
    ones: the same numbers to the last bit."""
    route = ROUTES[route_name]
    s = PlannerSettings()
    rng = np.random.default_rng(7)
    offsets, factors, nominal = _behaviours(s)
    for trial in range(60):
        n_k = int(trial % 5)
        case = _case(rng, route, s, n_k)
        if trial % 3 == 2:  # random behaviours, sometimes without the nominal one
            n_b = int(rng.integers(1, 12))
            off = rng.uniform(-1.6, 1.6, n_b)
            fac = rng.choice([0.0, 0.5, 1.0], n_b)
            nom = rng.random(n_b) < 0.2
        else:
            off, fac, nom = offsets, factors, nominal
        floors = None
        if n_k and trial % 4:
            floors = np.where(rng.random(n_k) < 0.5, rng.uniform(-1.0, 1.0, n_k), math.nan)
            if trial % 4 == 2:  # one target's floor on every hypothesis
                floors = np.full(n_k, float(rng.uniform(-1.0, 1.0)))
        exempt = rng.random(off.size) < 0.1 if trial % 2 else None
        astern = rng.random(n_k) < 0.5 if n_k else None
        past = rng.random(n_k) < 0.5 if n_k and trial % 2 else None  # the CPA past
        args = (route, s, case["start"], U, off, fac, nom, float(rng.uniform(-0.3, 0.3)),
                case["target_position"], case["target_velocity"], case["release_distance"])
        kw = {"floors": floors, "floor_exempt": exempt, "pass_astern": astern,
              "cpa_past": past}
        want = reference(*args, **kw)
        _assert_same(simulate(*args, **kw), want)
        # the returns stepped for the nominal behaviour alone, then kept (the
        # planner's memo of one step)
        memo: dict[Any, Any] = {}
        if nom.any():
            one = np.flatnonzero(nom)[:1]
            simulate(*args[:4], off[one], fac[one], nom[one], *args[7:], floors=floors,
                     pass_astern=astern, cpa_past=past, memo=memo)
        _assert_same(simulate(*args, **kw, memo=memo), want)
        assert not nom.any() or route.n_legs > 1 or memo
        if floors is not None:  # the floors lifting along the prediction
            kw["floor_release"] = rng.uniform(300.0, 1500.0, n_k)
            _assert_same(simulate(*args, **kw), reference(*args, **kw))


def test_the_nominal_behaviour_alone_is_its_row_of_every_behaviour() -> None:
    """The planner predicts the nominal behaviour alone before labelling (one
    behaviour, stepped in Python floats): the same numbers as its row among all."""
    route = ROUTES["one leg"]
    s = PlannerSettings()
    rng = np.random.default_rng(3)
    offsets, factors, nominal = _behaviours(s)
    n = int(np.flatnonzero(nominal)[0])
    for n_k in (0, 1, 3):
        case = _case(rng, route, s, n_k)
        floors = np.full(n_k, 0.2) if n_k else None
        args = (case["target_position"], case["target_velocity"], case["release_distance"])
        every = simulate(route, s, case["start"], U, offsets, factors, nominal, 0.1, *args,
                         floors=floors)
        alone = simulate(route, s, case["start"], U, offsets[[n]], factors[[n]],
                         nominal[[n]], 0.1, *args, floors=floors)
        assert np.array_equal(alone.position[0], every.position[n])
        assert np.array_equal(alone.course[0], every.course[n])
        assert np.array_equal(alone.rate[0], every.rate[n])


def _plan_run(steps: int, ellipse: bool) -> list[tuple[Any, ...]]:
    """Decisions of a planner among eight targets crossing from every side (the
    planner benchmark's encounter), own ship following each plan."""
    rng = np.random.default_rng(11)
    n = 8
    rows = []
    for i in range(n):
        tcpa = 350.0 + 300.0 * rng.random()
        course = math.radians(180.0 + 360.0 * i / n + 20.0 * rng.standard_normal())
        v = (3.0 + 4.0 * rng.random()) * np.array([math.cos(course), math.sin(course)])
        p = np.array([U * tcpa, 0.0]) - v * tcpa
        rows.append([p[0], p[1], v[0], v[1], course])
    base = np.array(rows)
    if ellipse:
        statics = [PlannerTarget(f"T{i}", semi_major=96.0, semi_minor=13.5) for i in range(n)]
        planner = ScenarioPlanner(Route([[0.0, 0.0], [50000.0, 0.0]]), U, statics,
                                  own_axes=(96.0, 13.5))
    else:
        statics = [PlannerTarget(f"T{i}", radius=40.0) for i in range(n)]
        planner = ScenarioPlanner(Route([[0.0, 0.0], [50000.0, 0.0]]), U, statics,
                                  own_radius=40.0, safety_distance=20.0)
    state = np.array([0.0, 0.0, 0.0, U, 0.0, 0.0])
    out = []
    for k in range(steps):
        t = 10.0 * k
        now = base.copy()
        now[:, 0:2] += base[:, 2:4] * t
        d = planner.plan(t, state, now)
        tr = d.trajectory
        out.append((d.course_offset, d.speed_factor, d.reason, d.cost, d.engaged,
                    tuple(sorted(d.situations.items())), tr.north.tobytes(),
                    tr.course.tobytes(), tr.speed.tobytes()))
        state = np.array([np.interp(t + 10.0, tr.t, tr.north),
                          np.interp(t + 10.0, tr.t, tr.east),
                          np.interp(t + 10.0, tr.t, tr.course),
                          np.interp(t + 10.0, tr.t, tr.speed), 0.0,
                          np.interp(t + 10.0, tr.t, tr.rate)])
    return out


@pytest.mark.parametrize("ellipse", [False, True])
def test_the_planner_decides_as_with_the_reference_prediction(
        ellipse: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """Among eight targets (labels engaged and released, floors, hypotheses of turning
    targets), the planner takes the same decisions with the same predicted
    trajectories as with the reference prediction and the geometry and risk of every
    row."""
    fast = _plan_run(60, ellipse)
    def oracle(*args: Any, memo: Any = None, **kw: Any) -> Prediction:
        return reference(*args, **kw)

    monkeypatch.setattr(planner_module, "simulate", oracle)
    def every_row(self: Any, pred: Prediction) -> Any:
        self.last = np.arange(pred.position.shape[0])  # every path its own
        return self._compute(pred)

    monkeypatch.setattr(geometry_memo.GeometryMemo, "__call__", every_row)
    slow = _plan_run(60, ellipse)
    assert any(d[4] for d in fast)  # some targets were engaged
    assert fast == slow
