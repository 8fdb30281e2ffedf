"""Crossing ahead: where own ship crosses a target's heading line, ahead of the target.

One measure, used by the run summary (``crossed_ahead_m``,
:mod:`vesselmpc.evaluation.seamanship`) and by the COLREGs scores (the ``ahead``
penalty of rules 13 and 15, :mod:`vesselmpc.evaluation.scoring`).

Own ship crosses the target's heading line where its side of that line changes
between two samples; the crossing point is interpolated linearly between them, and
its distance along the target's heading from the target (m, positive ahead) is the
crossing's distance. :func:`crossed_ahead_distance` gives the NEAREST crossing ahead
from a given sample on (the closest own ship came to cutting the target's bow),
None when every crossing is astern or there is none; a score asks whether it lies
within a distance (:func:`crossed_ahead_within`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def crossed_ahead_distance(own_ne: ArrayLike, target_ne: ArrayLike, target_heading: ArrayLike,
                           start: int = 0) -> float | None:
    """Distance (m) ahead of the target of own ship's nearest crossing of the target's
    heading line at or after sample ``start``; None when it crosses only astern or never.

    ``own_ne``, ``target_ne``: ``(n, 2)`` north/east positions (m) on one time grid;
    ``target_heading``: ``(n,)`` rad.
    """
    own = np.asarray(own_ne, dtype=float)[start:]
    tgt = np.asarray(target_ne, dtype=float)[start:]
    psi = np.asarray(target_heading, dtype=float)[start:]
    dn, de = own[:, 0] - tgt[:, 0], own[:, 1] - tgt[:, 1]
    c, s = np.cos(psi), np.sin(psi)
    along = c * dn + s * de  # own position along the target's heading (m, + ahead)
    lateral = -s * dn + c * de  # own position across it (m, + to the target's starboard)
    starboard = lateral > 0.0
    k = np.flatnonzero(starboard[1:] != starboard[:-1])
    if k.size == 0:
        return None
    gap = lateral[k] - lateral[k + 1]
    frac = np.divide(lateral[k], gap, out=np.zeros(k.size), where=gap != 0.0)
    at = along[k] + frac * (along[k + 1] - along[k])
    ahead = at[at > 0.0]
    return float(ahead.min()) if ahead.size else None


def crossed_ahead_within(own_ne: ArrayLike, target_ne: ArrayLike, target_heading: ArrayLike,
                         start: int, max_distance: float) -> bool:
    """Own ship crossed the target's heading line ahead of it, at most ``max_distance``
    (m) ahead, at or after sample ``start``."""
    d = crossed_ahead_distance(own_ne, target_ne, target_heading, start)
    return d is not None and d <= max_distance
