"""The arithmetic of the rule-17(c) course floors on the behaviours' commands: the
commands raised to the floors that bind them, and the test that lifts a floor once its
target is past and clear (:mod:`vesselmpc.planning.prediction`; the planner's own test,
:class:`vesselmpc.planning.stand_on_floors.StandOnFloors`)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray


def floor_released(dn: FloatArray, de: FloatArray, vn: FloatArray, ve: FloatArray,
                   own_vn: FloatArray, own_ve: FloatArray, back_vn: FloatArray,
                   back_ve: FloatArray, far: FloatArray) -> BoolArray:
    """``(B, K)``: whether a rule-17(c) floor no longer binds: the target (relative
    position ``dn, de`` ``(B, K)`` m, velocity ``vn, ve`` ``(K,)`` m/s) is at least
    ``far`` ``(K,)`` m away and its range opens both with own velocity ``(B,)`` and
    with the route resumed (velocity ``back`` ``(B,)``, m/s): it is past and clear, and
    a turn back to the route is no action to avoid collision with it."""
    on = dn * (vn[None, :] - own_vn[:, None]) + de * (ve[None, :] - own_ve[:, None])
    back = dn * (vn[None, :] - back_vn[:, None]) + de * (ve[None, :] - back_ve[:, None])
    return np.asarray((on > 0.0) & (back > 0.0) & (dn * dn + de * de >= far[None, :] ** 2),
                      dtype=bool)


def floor_raiser(floors: FloatArray, binding: BoolArray) -> Callable[[FloatArray], None]:
    """:func:`apply_floors` in place on commands ``(B,)`` for fixed ``floors`` and
    ``binding`` ``(B, F)``, the same numbers with fewer numpy calls when there is one
    floor (``-below`` is ``pi - (... % 2 pi)``, exactly)."""
    # the same floor twice (hypotheses of one target) raises the command once
    _, first = np.unique(floors, return_index=True)
    keep = np.sort(first)
    if all(np.array_equal(binding[:, j], binding[:, keep[0]]) for j in range(floors.size)):
        floors, binding = floors[keep], binding[:, keep]
    if floors.size != 1:
        def general(cmd: FloatArray) -> None:
            cmd[...] = apply_floors(cmd, floors, binding)
        return general
    floor = float(floors[0])
    bound = None if binding.all() else binding[:, 0]
    work = np.empty(binding.shape[0])

    def one(cmd: FloatArray) -> None:
        np.subtract(cmd, floor, out=work)
        np.add(work, np.pi, out=work)
        np.remainder(work, 2.0 * np.pi, out=work)
        np.subtract(np.pi, work, out=work)
        np.maximum(work, 0.0, out=work)
        if bound is not None:
            np.copyto(work, 0.0, where=~bound)
        np.add(cmd, work, out=cmd)
    return one


def apply_floors(cmd: FloatArray, floors: FloatArray, binding: BoolArray) -> FloatArray:
    """Raise the commands ``(B,)`` to the rule-17(c) floors ``(K,)`` where ``binding``
    ``(B, K)`` (the floor is finite and still holds for that behaviour)."""
    # how far to port of each floor the command is (<= 0: not below it)
    below = (cmd[:, None] - np.where(binding, floors[None, :], 0.0) + np.pi) \
        % (2.0 * np.pi) - np.pi
    raise_by = np.where(binding, np.maximum(-below, 0.0), 0.0).max(axis=1)
    return np.asarray(cmd + raise_by, dtype=float)

