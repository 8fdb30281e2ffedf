"""Which targets get the OCP's constraint slots, and in which slot.

The generated solver has a fixed number of target slots, so the cost of a step is
bounded by design whatever the traffic. Each step:

1. Screening (when there are more targets than slots): a target that cannot come
   within reach during the horizon is dropped and never costs a slot: with range
   ``d``, the two ships' speeds ``v_own`` and ``v_target`` and the horizon ``T``,
   no manoeuvre of own ship brings the two
   closer than ``d - (v_own + v_target) T``; when that exceeds the reach of the
   domains (long axes plus safety distance) the constraint cannot be active.
2. Ordering by risk: the closest approach over the horizon at the present
   velocities (clearance = that distance minus the reach; lower is more
   urgent), then the time of that approach (TCPA within the horizon), then range.
3. Stable slots: a target that keeps its slot from the last step stays in it (the
   solver's warm start and multipliers belong to the slot), new ones take free slots.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from vesselmpc.colav.cpa import as_pair
from vesselmpc.conventions import FloatArray


@dataclass(frozen=True)
class Candidate:
    """One target as the selection sees it.

    Attributes:
        id: target id.
        position: (north, east), m.
        velocity: (v_north, v_east), m/s.
        reach: centre distance beyond which the domains (with safety distance) cannot
            overlap, m (:attr:`vesselmpc.colav.domains.DomainPair.reach`).
    """

    id: str
    position: FloatArray
    velocity: FloatArray
    reach: float


@dataclass(frozen=True)
class Priority:
    """Risk figures of one target over the horizon (see :func:`priority`).

    Attributes:
        reachable: False when the target is screened out (cannot come within reach).
        clearance: closest approach within the horizon at the present velocities
            minus the reach, m.
        tcpa: time of that approach, clipped to [0, horizon], s.
        range: present centre distance, m.
    """

    reachable: bool
    clearance: float
    tcpa: float
    range: float

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.clearance, self.tcpa, self.range)


def priority(own_position: FloatArray, own_velocity: FloatArray, own_max_speed: float,
             target: Candidate, horizon: float) -> Priority:
    """The risk figures of ``target`` for a horizon of ``horizon`` s.

    ``own_max_speed`` (m/s) is the fastest own ship can go during the horizon (the
    screening bound); ``own_velocity`` (NED, m/s) its present velocity (the ordering).
    """
    # plain floats: this runs for every target at every step
    (pn, pe), (tn, te) = _pair(own_position), _pair(target.position)
    (vn, ve), (tvn, tve) = _pair(own_velocity), _pair(target.velocity)
    rn, re, wn, we = tn - pn, te - pe, tvn - vn, tve - ve
    rng = math.hypot(rn, re)
    reach = rng - (own_max_speed + math.hypot(tvn, tve)) * horizon
    reachable = reach <= target.reach
    vv = wn * wn + we * we
    tcpa = 0.0 if vv < 1e-12 else min(max(-(rn * wn + re * we) / vv, 0.0), horizon)
    dcpa = math.hypot(rn + wn * tcpa, re + we * tcpa)
    return Priority(reachable, dcpa - target.reach, tcpa, rng)


def _pair(value: FloatArray) -> tuple[float, float]:
    pair = as_pair(np.reshape(value, 2))
    if pair is None:  # np.reshape has raised already for anything but two numbers
        raise ValueError(f"expected a 2-vector, got {value!r}")
    return pair


def select_slots(own_position: FloatArray, own_velocity: FloatArray, own_max_speed: float,
                 targets: Sequence[Candidate], horizon: float, n_slots: int,
                 previous: Mapping[str, int] | None = None) -> dict[str, int]:
    """Target id -> slot for at most ``n_slots`` targets (see the module docstring)."""
    figures = [priority(own_position, own_velocity, own_max_speed, t, horizon)
               for t in targets]
    # screening only when the slots are short: a slot costs nothing when there is one
    # for every target, and the COLREGs side rows act beyond the domains' reach
    pool = (range(len(targets)) if len(targets) <= n_slots
            else (i for i, f in enumerate(figures) if f.reachable))
    ranked = sorted(pool, key=lambda i: figures[i].key)[:n_slots]
    chosen = [targets[i].id for i in ranked]
    previous = previous or {}
    slot_of: dict[str, int] = {}
    for tid in chosen:  # keep the slots of targets selected again
        slot = previous.get(tid)
        if slot is not None and 0 <= slot < n_slots and slot not in slot_of.values():
            slot_of[tid] = slot
    free = iter(s for s in range(n_slots) if s not in set(slot_of.values()))
    for tid in chosen:
        if tid not in slot_of:
            slot_of[tid] = next(free)
    return slot_of
