"""The behaviours' own-ship prediction (``planning/prediction.py``): the return rule."""

import math

import numpy as np

from vesselmpc.planning.predicted_paths import OwnStart
from vesselmpc.planning.prediction import simulate
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

U = 5.0


def _alongside(pass_astern: bool, factor: float) -> tuple[int, float]:
    """Own ship 800 m to starboard of a northbound route, a target on the route abeam
    to port on the same course and speed; one behaviour: the route's course held at
    ``factor`` x route speed until clear. Returns its first step of the return and
    the closest predicted distance to the target after it (m)."""
    s = PlannerSettings()
    t = np.arange(s.steps + 1) * s.time_step
    target = np.stack([U * t, np.zeros_like(t)], axis=-1)[None]  # (1, T+1, 2)
    pred = simulate(Route([[0.0, 0.0], [30000.0, 0.0]]), s, OwnStart(0.0, 800.0, 0.0, U), U,
                    np.array([0.0]), np.array([factor]), np.array([False]), 0.0, target,
                    np.array([[U, 0.0]]), np.array([250.0]),
                    pass_astern=np.array([pass_astern]))
    step = int(pred.clear_step[0])
    gap = np.hypot(*(pred.position[0] - target[0]).T)
    return step, float(gap[step:].min()) if step <= s.steps else math.inf


def test_a_vessel_alongside_is_clear_once_the_way_back_passes_astern_of_it() -> None:
    """The old rule (the range would keep opening on the way back) never lets own
    ship return across the wake of a vessel on a near-parallel course; the astern
    rule does once the target has drawn ahead, and the way back keeps the release
    distance."""
    s = PlannerSettings()
    never = s.steps + 1
    # alongside at the same speed: the return would close the range, either rule
    assert _alongside(False, 1.0)[0] == never
    assert _alongside(True, 1.0)[0] == never
    # slowed down, the target draws ahead; the old rule still waits for ever
    assert _alongside(False, 0.5)[0] == never
    step, closest = _alongside(True, 0.5)
    assert 0 < step < never
    assert closest > 200.0  # the way back crosses its wake well astern
