"""Own-ship response to every behaviour over the long horizon (vectorised numpy).

The response model is the simplest one that keeps a ship's envelope: course and speed
follow their commands with first-order lags, the rate of turn and the acceleration
clipped to the ship's limits. A behaviour ``(course offset, speed factor)`` steers
the path course plus the offset at the reduced speed until the engaged targets are
past and clear in the prediction (beyond the preferred passing distance, and the
range would keep opening if own ship resumed the route), and from then on returns to
the route by line of sight at route speed (rule 8(d)). The nominal behaviour follows
the route from the start; the "parallel" behaviour (offset 0, not nominal) keeps the
route's course on a parallel track until clear.

Rule 17(c): a target for which own ship is the stand-on vessel and which is on own
port side carries a *course floor*, own heading when it was labelled; no behaviour
steers to port of it over the whole horizon (the planner drops the floor once the
target's label is released or the target is on the starboard side, so the NMPC
never anticipates a return to the route towards it). With ``floor_release`` a floor
binds a behaviour only until its target is, in that behaviour's prediction, past and
clear as the planner releases labels (at least that far and the range opening both
on the predicted course and with the route resumed): the path the ship will take
once the label is released, which the planner checks against the chart (a floor
held over 900 s ran every starboard alteration straight on into the islands ahead).
"""

from __future__ import annotations

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, IntArray
from vesselmpc.planning.floors import apply_floors
from vesselmpc.planning.predicted_paths import OwnStart, Prediction, ReturnMemo
from vesselmpc.planning.route import Route
from vesselmpc.planning.route_return import step_returns
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.planning.stepwise_prediction import simulate_stepwise


def simulate(route: Route, settings: PlannerSettings, start: OwnStart, route_speed: float,
             offsets: FloatArray, factors: FloatArray, nominal: BoolArray, hold_course: float,
             target_position: FloatArray, target_velocity: FloatArray,
             release_distance: FloatArray, floors: FloatArray | None = None,
             floor_exempt: BoolArray | None = None,
             pass_astern: BoolArray | None = None,
             cpa_past: BoolArray | None = None,
             floor_release: FloatArray | None = None,
             memo: ReturnMemo | None = None) -> Prediction:
    """Simulate every behaviour.

    Args:
        route: the nominal route.
        settings: horizon, step and response model.
        start: own ship now.
        route_speed: nominal speed, m/s.
        offsets: ``(B,)`` course offsets, rad.
        factors: ``(B,)`` speed factors.
        nominal: ``(B,)`` True for the behaviour that follows the route from the start.
        hold_course: the course the offsets apply to (the route's course here), rad.
        target_position: ``(K, T+1, 2)`` predictions of the engaged targets.
        target_velocity: ``(K, 2)`` their velocities, m/s.
        release_distance: ``(K,)`` the distance beyond which a target counts as clear, m.
        floors: ``(K,)`` rule-17(c) course floors of the engaged targets, rad (NaN:
            none; see the module docstring), binding over the whole horizon.
        floor_exempt: ``(B,)`` True for behaviours the floors do not bind.
        pass_astern: ``(K,)`` True for targets that also count as clear when the
            route resumed now (straight, at route speed) passes astern of them beyond
            the release distance, though the range still closes (a stand-on ship
            that has let a vessel on a near-parallel course draw ahead returns to
            the route across its wake; the range of a vessel running alongside
            never opens). None: no target.
        cpa_past: ``(K,)`` True for targets that count as clear only once the range
            opens on the held course too (the CPA is past: head-on and give-way
            ships under ``manoeuvre = "committed"``); None: none.
        floor_release: None (the floors bind throughout), or ``(K,)`` ranges, m:
            target k's floor stops binding a behaviour from the first step at which
            target k is at least ``floor_release[k]`` away and its range opens both
            with own predicted velocity and with the route resumed at route speed
            (the planner's own test,
            :func:`~vesselmpc.planning.floors.floor_released`).
        memo: returns to the route stepped before from the same start, with the same
            route, settings and route speed (a dict the caller keeps for one plan;
            None: none), taken from and added to.

    Without ``floor_release`` a behaviour's command is constant until its return
    (the held course raised to the floors, the reduced speed), so the response up to
    the return is simulated first for every behaviour at once (:func:`_held`), the
    return step is found on it for every step and target in one go (:func:`_clear_steps`),
    and only the returns to the route are then stepped
    (:func:`~vesselmpc.planning.route_return.step_returns`): the same
    arithmetic in the same order as one step at a time for every behaviour, so the
    same numbers, with a third of the numpy calls.
    """
    if floor_release is not None:
        return simulate_stepwise(route, settings, start, route_speed, offsets, factors,
                                 nominal, hold_course, target_position, target_velocity,
                                 release_distance, floors=floors, floor_exempt=floor_exempt,
                                 pass_astern=pass_astern, floor_release=floor_release,
                                 cpa_past=cpa_past)
    n_b = offsets.size
    steps = settings.steps
    fl = np.zeros(0) if floors is None else np.asarray(floors, dtype=float).reshape(-1)
    has_floor = np.isfinite(fl)
    fl = fl[has_floor]
    binding = np.broadcast_to(has_floor[has_floor], (n_b, fl.size)).copy()  # (B, F)
    if floor_exempt is not None:
        binding &= ~np.asarray(floor_exempt, dtype=bool)[:, None]
    raw = hold_course + offsets
    held = apply_floors(raw, fl, binding) if binding.any() else raw
    slow = factors * route_speed
    n_k = target_position.shape[0]
    if n_k == 0 or nominal.all():  # every behaviour returns at once
        state = np.empty((steps + 1, 2, n_b))
        position = np.empty((steps + 1, 2, n_b))
        rate = np.empty((steps + 1, n_b))
        state[0, 0], state[0, 1] = start.course, max(start.speed, 0.0)
        position[0, 0], position[0, 1] = start.north, start.east
        clear_step = np.zeros(n_b, dtype=np.int64)
    else:
        state, position, rate = _held(settings, start, held, slow)
        astern = (np.zeros(n_k, dtype=bool) if pass_astern is None
                  else np.asarray(pass_astern, dtype=bool).reshape(n_k))
        past = (np.zeros(n_k, dtype=bool) if cpa_past is None
                else np.asarray(cpa_past, dtype=bool).reshape(n_k))
        clear_step = _clear_steps(route, settings, route_speed, position, nominal,
                                  target_position, target_velocity, release_distance, astern,
                                  state, past)
    step_returns(route, settings, route_speed, state, position, rate, clear_step, raw, slow,
                 fl, binding, memo)
    rate[steps] = rate[steps - 1]
    return Prediction(t=np.arange(steps + 1, dtype=float) * settings.time_step,
                      position=np.ascontiguousarray(position.transpose(2, 0, 1)),
                      course=np.ascontiguousarray(state[:, 0, :].T),
                      speed=np.ascontiguousarray(state[:, 1, :].T),
                      rate=np.ascontiguousarray(rate.T), clear_step=clear_step)



def _lag(start: float, command: float, steps: int, time_constant: float, limit: float,
         dt: float, wrap: bool) -> tuple[list[float], list[float]]:
    """One first-order response to a constant command in Python floats, the arithmetic
    of :func:`~vesselmpc.planning.route_return.step_returns` (the course error wrapped
    with ``wrap``, the speed kept >= 0 without): the ``steps + 1`` values and the
    ``steps`` rates. A value that no longer changes is a fixed point of the step and is
    repeated."""
    pi, two_pi = np.pi, 2.0 * np.pi
    values, rates = [start], []
    x = start
    for n in range(steps):
        e = ((command - x + pi) % two_pi - pi) if wrap else (command - x)
        r = e / time_constant
        r = r if r >= -limit else -limit
        r = r if r <= limit else limit
        after = x + r * dt
        if not wrap:
            after = after if after >= 0.0 else 0.0
        values.append(after)
        rates.append(r)
        if after == x:
            values.extend([after] * (steps - 1 - n))
            rates.extend([r] * (steps - 1 - n))
            break
        x = after
    return values, rates


def _held(settings: PlannerSettings, start: OwnStart, held: FloatArray,
          slow: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Every behaviour on its held course and reduced speed over the whole horizon:
    ``(T+1, 2, B)`` course (rad) and speed (m/s), ``(T+1, 2, B)`` north/east (m) and
    ``(T+1, B)`` rate of turn (rad/s, the last one unset). The course and the speed
    respond independently, each computed once per distinct command."""
    dt, steps, n_b = settings.time_step, settings.steps, held.size
    state = np.empty((steps + 1, 2, n_b))
    rate = np.empty((steps + 1, n_b))
    u0 = max(start.speed, 0.0)
    for column, commands in ((0, held), (1, slow)):
        distinct: dict[float, int] = {}
        index = np.array([distinct.setdefault(float(c), len(distinct)) for c in commands])
        runs = [_lag(start.course, c, steps, settings.course_time_constant,
                     settings.turn_rate, dt, True) if column == 0 else
                _lag(u0, c, steps, settings.speed_time_constant, settings.acceleration, dt,
                     False) for c in distinct]
        state[:, column] = np.array([r[0] for r in runs]).T[:, index]
        if column == 0:
            rate[:steps] = np.array([r[1] for r in runs]).T[:, index]
    position = np.empty((steps + 1, 2, n_b))
    position[0, 0] = start.north
    position[0, 1] = start.east
    chi = np.ascontiguousarray(state[1:, 0])
    position[1:, 0] = state[1:, 1] * np.cos(chi) * dt
    position[1:, 1] = state[1:, 1] * np.sin(chi) * dt
    np.cumsum(position, axis=0, out=position)
    return state, position, rate


_CLEAR_BLOCK = 30
"""Prediction steps tested at a time for the return (the behaviours that return in a
block are not tested in the next)."""


def _clear_steps(route: Route, settings: PlannerSettings, route_speed: float,
                 position: FloatArray, nominal: BoolArray, target_position: FloatArray,
                 target_velocity: FloatArray, release_distance: FloatArray,
                 astern: BoolArray, state: FloatArray, past: BoolArray) -> IntArray:
    """``(B,)`` every behaviour's first step of the return to the route (T+1: never;
    0 for the nominal one) on its held motion ``position`` ``(T+1, 2, B)`` m: the first
    step at which every engaged target is past and clear (:func:`simulate`), tested
    for every behaviour and target over ``_CLEAR_BLOCK`` steps at a time (``state``
    ``(T+1, 2, B)``: the held course and speed; ``past`` ``(K,)``: the targets whose
    CPA must be past, :func:`_clear_now`)."""
    steps = settings.steps
    n_b = position.shape[2]
    clear_step = np.where(nominal, 0, steps + 1).astype(np.int64)
    if target_position.shape[0] == 0:
        return np.zeros(n_b, dtype=np.int64)
    pending = np.flatnonzero(~nominal)
    for lo in range(0, steps, _CLEAR_BLOCK):
        if pending.size == 0:
            break
        hi = min(lo + _CLEAR_BLOCK, steps)
        now = _clear_now(route, settings, route_speed, position[lo:hi][:, :, pending],
                         target_position[:, lo:hi], target_velocity, release_distance,
                         astern, state[lo:hi][:, :, pending], past)
        hit = now.any(axis=0)
        clear_step[pending[hit]] = lo + np.argmax(now[:, hit], axis=0)
        pending = pending[~hit]
    return clear_step


def _clear_now(route: Route, settings: PlannerSettings, route_speed: float,
               position: FloatArray, target_position: FloatArray,
               target_velocity: FloatArray, release_distance: FloatArray,
               astern: BoolArray, state: FloatArray, past: BoolArray) -> BoolArray:
    """``(N, B)``: every engaged target past and clear of the behaviours at positions
    ``(N, 2, B)`` m (targets at ``(K, N, 2)``; ``state`` ``(N, 2, B)`` the held
    course, rad, and speed, m/s).

    Past and clear: beyond the release distance and the range opening if own ship
    resumed the route now; for the targets ``past`` the range opening on the held
    course too (the CPA is past: the return never turns towards a ship still
    closing, and at its CPA own ship still holds the alteration)."""
    north, east = position[:, 0], position[:, 1]  # (N, B)
    los = route.los_course_ne(north, east, settings.lookahead, settings.max_intercept)
    tn = target_position[..., 0].T[:, None, :]  # (N, 1, K)
    te = target_position[..., 1].T[:, None, :]
    vn, ve = target_velocity[:, 0], target_velocity[:, 1]
    release2 = release_distance ** 2
    # past and clear: beyond the release distance, and the range would keep opening
    # if own ship resumed the route now
    dn = tn - north[..., None]  # (N, B, K)
    de = te - east[..., None]
    wn = vn - (route_speed * np.cos(los))[..., None]
    we = ve - (route_speed * np.sin(los))[..., None]
    dot = dn * wn + de * we
    ok = (dot > 0.0) & (dn * dn + de * de > release2)
    if past.any():
        chi, u = state[:, 0], state[:, 1]  # (N, B)
        hn = vn - (u * np.cos(chi))[..., None]
        he = ve - (u * np.sin(chi))[..., None]
        ok &= (dn * hn + de * he > 0.0) | ~past
    if astern.any():
        # the straight return's CPA: beyond the release distance, with own ship
        # astern of the target there
        a = np.flatnonzero(astern)
        dn, de, wn, we, dot = dn[..., a], de[..., a], wn[..., a], we[..., a], dot[..., a]
        w2 = np.maximum(wn * wn + we * we, 1e-12)
        t_cpa = np.maximum(-dot / w2, 0.0)
        cn, ce = dn + wn * t_cpa, de + we * t_cpa
        ok[..., a] |= (cn * vn[a] + ce * ve[a] > 0.0) & (cn * cn + ce * ce > release2[a])
    now: BoolArray = np.all(ok, axis=2)
    return now

