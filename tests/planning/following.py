"""Own ship following each plan of a planner exactly (no solver): the hand-built
closed loop of the planner tests."""

from collections.abc import Callable

import numpy as np

from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import ScenarioPlanner


def follow(p: ScenarioPlanner, target: Callable[[float], np.ndarray], duration: float,
           step: float, start: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Decision]]:
    """Own ship from ``start`` (``[x, y, psi, u, v, r]``) on each plan's trajectory
    every ``step`` s until ``duration`` s, the target rows at time t ``target(t)``
    ``(K, 5)``: the times, own states, target rows ``(N, K, 5)`` and decisions."""
    state = np.asarray(start, dtype=float).copy()
    ts, states, rows, decisions = [], [], [], []
    t = 0.0
    while t <= duration:
        r = target(t)
        d = p.plan(t, state, r)
        ts.append(t)
        states.append(state.copy())
        rows.append(r)
        decisions.append(d)
        tr = d.trajectory
        nxt = t + step
        state = np.array([np.interp(nxt, tr.t, tr.north), np.interp(nxt, tr.t, tr.east),
                          np.interp(nxt, tr.t, tr.course), np.interp(nxt, tr.t, tr.speed),
                          0.0, np.interp(nxt, tr.t, tr.rate)])
        t = nxt
    return np.array(ts), np.array(states), np.array(rows), decisions
