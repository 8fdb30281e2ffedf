"""Closest point of approach of constant-velocity pairs (vectorised over ``(..., 2)``).

With relative position ``r = p_t - p_o`` and relative velocity ``w = v_t - v_o`` (NED):
``TCPA = -(r . w) / |w|^2`` (s, negative when the CPA is past) and
``DCPA = |r + w TCPA|`` (m). With ``|w|`` below ``min_relative_speed`` the range does
not change: ``TCPA = 0`` and ``DCPA`` is the current range.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray

PassingSide = Literal["port", "starboard", "none"]


class ClosestApproach(NamedTuple):
    """DCPA (m), TCPA (s), current range (m) and range rate (m/s, > 0 opening)."""

    dcpa: FloatArray
    tcpa: FloatArray
    range: FloatArray
    range_rate: FloatArray


def closest_approach(own_position: ArrayLike, own_velocity: ArrayLike,
                     target_position: ArrayLike, target_velocity: ArrayLike,
                     min_relative_speed: float = 1e-9) -> ClosestApproach:
    """DCPA/TCPA of constant-velocity pairs; inputs broadcast over ``(..., 2)`` (m, m/s)."""
    own_p, own_v = as_pair(own_position), as_pair(own_velocity)
    tgt_p, tgt_v = as_pair(target_position), as_pair(target_velocity)
    if own_p is not None and own_v is not None and tgt_p is not None and tgt_v is not None:
        return _closest_approach_pair(*own_p, *own_v, *tgt_p, *tgt_v, min_relative_speed)
    r = np.asarray(target_position, dtype=float) - np.asarray(own_position, dtype=float)
    w = np.asarray(target_velocity, dtype=float) - np.asarray(own_velocity, dtype=float)
    r, w = np.broadcast_arrays(r, w)
    w2 = np.sum(w * w, axis=-1)
    rw = np.sum(r * w, axis=-1)
    moving = w2 > min_relative_speed**2
    tcpa = np.where(moving, -rw / np.where(moving, w2, 1.0), 0.0)
    at_cpa = r + w * tcpa[..., None]
    rng = np.hypot(r[..., 0], r[..., 1])
    rate = np.where(rng > 0.0, rw / np.where(rng > 0.0, rng, 1.0), 0.0)
    return ClosestApproach(np.hypot(at_cpa[..., 0], at_cpa[..., 1]), tcpa, rng, rate)


def as_pair(value: ArrayLike) -> tuple[float, float] | None:
    """``(a, b)`` as Python floats of one 2-vector (shape (2,)), else None (an array of
    several, for the vectorised forms). Converting first gives the same floats as
    numpy's ``asarray(value, dtype=float)``."""
    array = value if isinstance(value, np.ndarray) else np.asarray(value, dtype=float)
    if array.shape != (2,):
        return None
    first, second = array.tolist()
    return float(first), float(second)


def _closest_approach_pair(on: float, oe: float, vn: float, ve: float, tn: float, te: float,
                           tvn: float, tve: float,
                           min_relative_speed: float) -> ClosestApproach:
    """One pair in Python floats: the same operations in the same order as the
    vectorised form (so the same results), without numpy's per-call overhead (one
    pair is the common call, once per target and step)."""
    rn, re, wn, we = tn - on, te - oe, tvn - vn, tve - ve
    w2 = wn * wn + we * we
    rw = rn * wn + re * we
    tcpa = -rw / w2 if w2 > min_relative_speed**2 else 0.0
    rng = np.hypot(rn, re)
    rate = rw / rng if rng > 0.0 else 0.0
    return ClosestApproach(np.asarray(np.hypot(rn + wn * tcpa, re + we * tcpa)),
                           np.asarray(tcpa), np.asarray(rng), np.asarray(rate))


def lateral_offset_at_cpa(own_position: ArrayLike, own_velocity: ArrayLike, own_heading: ArrayLike,
                          target_position: ArrayLike, target_velocity: ArrayLike) -> FloatArray:
    """Target's offset from own heading line at the CPA (m): positive to starboard.

    Its sign is the sign of the target's relative bearing at the CPA (own heading
    constant, CV motion of both).
    """
    cpa = closest_approach(own_position, own_velocity, target_position, target_velocity)
    r = np.asarray(target_position, dtype=float) - np.asarray(own_position, dtype=float)
    w = np.asarray(target_velocity, dtype=float) - np.asarray(own_velocity, dtype=float)
    at_cpa = r + w * cpa.tcpa[..., None]
    psi = np.asarray(own_heading, dtype=float)
    return np.asarray(-np.sin(psi) * at_cpa[..., 0] + np.cos(psi) * at_cpa[..., 1])


def passing_side(own_position: ArrayLike, own_velocity: ArrayLike, own_heading: float,
                 target_position: ArrayLike, target_velocity: ArrayLike,
                 tolerance: float = 1e-6) -> PassingSide:
    """Side of OWN ship on which the target passes: from its relative bearing at CPA.

    ``"none"`` when the target is on own heading line at the CPA (within
    ``tolerance`` m): dead ahead/astern or a collision.
    """
    offset = float(lateral_offset_at_cpa(own_position, own_velocity, own_heading,
                                         target_position, target_velocity))
    if offset > tolerance:
        return "starboard"
    if offset < -tolerance:
        return "port"
    return "none"
