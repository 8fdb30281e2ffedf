"""Own ship's first alteration of course for each target, and its side for the run.

One measure for the run summary (``first_alteration`` per target and the run's
``first_course_change``) and the campaign tables (``first_alteration_*`` columns).

The alteration is measured from own HEADING (never from the course over ground,
which flips when the surge speed is near zero) against the heading the route asks
for (:func:`heading_deviation`): the course the route asks for at that point (the
nearest leg's bearing in planned mode, the reference's heading in tracking mode, see
:func:`vesselmpc.evaluation.route.route_course`) plus the crab angle a current forces
on a ship that makes that course good (:func:`current_crab`). So neither a crab nor a
turn of the route is an alteration, and an alteration under way counts with its true
side relative to the route.

- *first alteration* of a target: the first excursion of that deviation beyond
  ``ALTERATION_THRESHOLD_DEG``, held there for at least ``ALTERATION_HELD_S`` (a
  shorter one is the yaw of a ship keeping its course, not an alteration), that is
  under way when the target is first labelled (not safe), or starts after it (so an
  alteration already made for another target counts for this one too, from its
  start). ``t_s`` its start (where the heading began to turn that way), ``range_m``
  the target's range then, ``tcpa_s`` the constant-velocity time to the CPA then,
  ``side`` the side of the excursion, ``size_deg`` the largest deviation on that side
  within ``ALTERATION_WINDOW_S`` of the start.
- *first course change* of the run: the side of the earliest first alteration over
  the targets (:func:`earliest_side`), so the two never disagree.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, StateIndex, wrap_angle
from vesselmpc.evaluation.labels import labelled
from vesselmpc.evaluation.route import route_course
from vesselmpc.models.dynamics import DisturbanceIndex
from vesselmpc.targets.motion import KinematicsColumn

ALTERATION_THRESHOLD_DEG = 5.0
ALTERATION_WINDOW_S = 300.0
ALTERATION_HELD_S = 10.0
_POSITION = slice(StateIndex.X, StateIndex.Y + 1)
_MIN_SPEED = 1e-3  # m/s through the water below which no course is made good


def current_crab(record: Any, course: FloatArray) -> FloatArray:
    """Heading offset (rad, + starboard) that makes ``course`` (rad, per fine sample)
    good over ground against the recorded current, at own speed through the water:
    ``-asin(c_perp / U_r)`` with ``c_perp`` the current across the course (+ towards
    starboard); zero without a current."""
    x = np.asarray(record.fine_x, dtype=float)
    w = getattr(record, "fine_w", None)
    zero = np.zeros(x.shape[0])
    if w is None or np.ndim(w) != 2 or np.shape(w)[0] != x.shape[0] \
            or np.shape(w)[1] <= DisturbanceIndex.CURRENT_EAST:
        return zero
    cn = np.asarray(w[:, DisturbanceIndex.CURRENT_NORTH], dtype=float)
    ce = np.asarray(w[:, DisturbanceIndex.CURRENT_EAST], dtype=float)
    if not (np.any(cn) or np.any(ce)):
        return zero
    psi = x[:, StateIndex.PSI]
    u_r = x[:, StateIndex.U] - (cn * np.cos(psi) + ce * np.sin(psi))
    v_r = x[:, StateIndex.V] - (-cn * np.sin(psi) + ce * np.cos(psi))
    speed = np.hypot(u_r, v_r)
    across = -np.sin(course) * cn + np.cos(course) * ce
    ratio = np.divide(across, speed, out=np.zeros_like(speed), where=speed > _MIN_SPEED)
    return np.asarray(-np.arcsin(np.clip(ratio, -1.0, 1.0)))


def heading_deviation(record: Any) -> FloatArray:
    """Own heading minus the heading the route asks for (rad, + starboard), on the
    fine grid (see the module docstring)."""
    x = np.asarray(record.fine_x, dtype=float)
    course = route_course(record, np.asarray(record.fine_t, dtype=float), x[:, _POSITION])
    return np.asarray(wrap_angle(x[:, StateIndex.PSI] - course - current_crab(record, course)))


def _held(outside: BoolArray, min_len: int) -> BoolArray:
    """``outside`` without its runs shorter than ``min_len`` samples (a run that lasts
    to the end of the record is kept)."""
    out = outside.copy()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], outside.astype(np.int8), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if b - a < min_len and b < outside.size:
            out[a:b] = False
    return out


def _excursion_start(dev: FloatArray, at: int, threshold: float,
                     min_len: int = 1) -> int | None:
    """Index where the excursion under way at ``at`` (or the next one) starts; only
    excursions held for ``min_len`` samples count."""
    outside = _held(np.abs(dev) > threshold, min_len)
    if outside[at]:
        inside = np.flatnonzero(~outside[:at])
        return int(inside[-1] + 1) if inside.size else 0
    later = np.flatnonzero(outside[at:])
    return None if later.size == 0 else int(at + later[0])


def first_alterations(record: Any) -> list[dict[str, Any] | None]:
    """The first alteration of each target of the record, in order (None: own ship
    made none after the target's first label, or it was never labelled)."""
    if record.n_targets == 0:
        return []
    ft = np.asarray(record.fine_t, dtype=float)
    own = np.asarray(record.fine_x, dtype=float)
    psi = own[:, StateIndex.PSI]
    own_v = np.stack([own[:, StateIndex.U] * np.cos(psi) - own[:, StateIndex.V] * np.sin(psi),
                      own[:, StateIndex.U] * np.sin(psi) + own[:, StateIndex.V] * np.cos(psi)],
                     axis=1)
    dev = heading_deviation(record)
    threshold = math.radians(ALTERATION_THRESHOLD_DEG)
    step = float(ft[1] - ft[0]) if ft.size > 1 else 1.0
    window = max(1, round(ALTERATION_WINDOW_S / max(step, 1e-9)))
    held = max(1, round(ALTERATION_HELD_S / max(step, 1e-9)))
    out: list[dict[str, Any] | None] = []
    for i, info in enumerate(record.targets):
        ivs = labelled(record, info.id)
        if not ivs:
            out.append(None)
            continue
        ka = min(int(np.searchsorted(ft, ivs[0][0])), ft.size - 1)
        ks = _excursion_start(dev, ka, threshold, held)
        if ks is None:
            out.append(None)
            continue
        side = 1.0 if dev[ks] > 0 else -1.0
        # back to where the turn began: time, range and TCPA are taken there, with the
        # velocities before the alteration (a 5 deg heading change alone moves the
        # TCPA of a nearly parallel target by minutes)
        while ks > 0 and side * dev[ks - 1] < side * dev[ks]:
            ks -= 1
        tgt = np.asarray(record.targets_fine[i], dtype=float)
        rel = tgt[ks, KinematicsColumn.NORTH:KinematicsColumn.EAST + 1] - own[ks, _POSITION]
        rv = tgt[ks, KinematicsColumn.V_NORTH:KinematicsColumn.V_EAST + 1] - own_v[ks]
        vv = float(rv @ rv)
        out.append({"t_s": float(ft[ks]), "range_m": float(np.hypot(rel[0], rel[1])),
                    "tcpa_s": -float(rel @ rv) / vv if vv > 1e-9 else math.inf,
                    "side": "starboard" if side > 0 else "port",
                    "size_deg": float(np.degrees(np.max(side * dev[ks:ks + window])))})
    return out


def earliest(alterations: Iterable[dict[str, Any] | None]) -> dict[str, Any] | None:
    """The earliest of several first alterations (None: none)."""
    found = [a for a in alterations if a is not None]
    return min(found, key=lambda a: float(a["t_s"])) if found else None


def earliest_side(alterations: Iterable[dict[str, Any] | None]) -> str | None:
    """Side of the earliest first alteration: ``"starboard"``, ``"port"`` or None."""
    first = earliest(alterations)
    return None if first is None else str(first["side"])


def first_course_change(record: Any) -> str | None:
    """Side of own ship's first alteration of the run (see the module docstring)."""
    return earliest_side(first_alterations(record))
