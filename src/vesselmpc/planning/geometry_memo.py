"""The geometry of one step's predicted paths against the targets' predictions,
computed once per distinct path (:class:`GeometryMemo`), and the rows of a geometry
(:func:`take_rows`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from vesselmpc.conventions import IntArray
from vesselmpc.planning import cost as costs
from vesselmpc.planning.predicted_paths import Prediction, take


class GeometryMemo:
    """The geometry (given as ``compute``: the planner's, the worst of each target's
    hypotheses) of predicted paths against one step's target predictions, computed
    once per distinct path: behaviours whose paths are the same to the last bit
    (those that return to the route at once, every one without an engaged target) and
    the paths a later prediction of the step shares with an earlier one (the nominal
    behaviour predicted alone, then with every behaviour) take the rows computed
    before. Each behaviour's geometry depends on its own path only, so the result is
    the same as computing every row."""

    def __init__(self, compute: Callable[[Prediction], costs.Geometry]) -> None:
        self._compute = compute
        self._index: dict[bytes, int] = {}
        self._parts: list[costs.Geometry] = []
        self._bank: costs.Geometry | None = None
        self.last: IntArray = np.zeros(0, dtype=np.intp)
        """Of the last prediction: every behaviour's path (the same number for the
        same path)."""

    def __call__(self, pred: Prediction) -> costs.Geometry:
        keys = [p.tobytes() + c.tobytes() for p, c in zip(pred.position, pred.course,
                                                          strict=True)]
        new: dict[bytes, int] = {}
        for b, key in enumerate(keys):
            if key not in self._index and key not in new:
                new[key] = b
        if new:
            part = self._compute(take(pred, np.fromiter(new.values(), dtype=np.intp)))
            base = len(self._index)
            for j, key in enumerate(new):
                self._index[key] = base + j
            self._parts.append(part)
            self._bank = None
        if self._bank is None:
            self._bank = _concat(self._parts)
        self.last = np.array([self._index[k] for k in keys], dtype=np.intp)
        return take_rows(self._bank, self.last)


def _concat(parts: list[costs.Geometry]) -> costs.Geometry:
    """Geometries of behaviours one after the other (first axis)."""
    if len(parts) == 1:
        return parts[0]
    fields = [f.name for f in dataclasses.fields(costs.Geometry)]
    return costs.Geometry(**{f: np.concatenate([np.broadcast_to(
        getattr(g, f), g.distance.shape if f == "contact" else getattr(g, f).shape)
        for g in parts], axis=0) for f in fields})


def take_rows(geo: costs.Geometry, index: IntArray) -> costs.Geometry:
    """The geometry of the behaviours ``index``."""
    contact = np.broadcast_to(geo.contact, geo.distance.shape)
    return costs.Geometry(distance=geo.distance[index], contact=contact[index],
                          cpa_index=geo.cpa_index[index], min_distance=geo.min_distance[index],
                          lateral_at_cpa=geo.lateral_at_cpa[index],
                          crosses_ahead=geo.crosses_ahead[index],
                          ahead_distance=geo.ahead_distance[index])

