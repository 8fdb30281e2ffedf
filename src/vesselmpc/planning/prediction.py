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

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class OwnStart:
    """Own ship at the start of a plan: position m, course rad, speed m/s."""

    north: float
    east: float
    course: float
    speed: float


@dataclass(frozen=True)
class Prediction:
    """Predicted own-ship motion of ``B`` behaviours on ``T + 1`` times.

    Attributes:
        t: times from the start of the plan, s, ``(T+1,)``.
        position: ``(B, T+1, 2)`` north/east, m.
        course: ``(B, T+1)`` rad (continuous, not wrapped).
        speed: ``(B, T+1)`` m/s.
        rate: ``(B, T+1)`` rate of turn, rad/s (the last one repeated).
        clear_step: ``(B,)`` first step of the return to the route (T+1: never).
    """

    t: FloatArray
    position: FloatArray
    course: FloatArray
    speed: FloatArray
    rate: FloatArray
    clear_step: IntArray


ReturnMemo = dict[tuple[object, ...], tuple[FloatArray, ...]]
"""Returns to the route already stepped for one start of a plan (:func:`simulate`'s
``memo``): by step of the return, held course and speed before it (rad, m/s) and the
floors that bind it, the course, speed, north, east after every step from there and
the rates of turn."""


def simulate(route: Route, settings: PlannerSettings, start: OwnStart, route_speed: float,
             offsets: FloatArray, factors: FloatArray, nominal: BoolArray, hold_course: float,
             target_position: FloatArray, target_velocity: FloatArray,
             release_distance: FloatArray, floors: FloatArray | None = None,
             floor_exempt: BoolArray | None = None,
             pass_astern: BoolArray | None = None,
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
        floor_release: None (the floors bind throughout), or ``(K,)`` ranges, m:
            target k's floor stops binding a behaviour from the first step at which
            target k is at least ``floor_release[k]`` away and its range opens both
            with own predicted velocity and with the route resumed at route speed
            (the planner's own test, :func:`floor_released`).
        memo: returns to the route stepped before from the same start, with the same
            route, settings and route speed (a dict the caller keeps for one plan;
            None: none), taken from and added to.

    Without ``floor_release`` a behaviour's command is constant until its return
    (the held course raised to the floors, the reduced speed), so the response up to
    the return is simulated first for every behaviour at once (:func:`_held`), the
    return step is found on it for every step and target in one go (:func:`_clear_steps`),
    and only the returns to the route are then stepped (:func:`_returns`): the same
    arithmetic in the same order as one step at a time for every behaviour, so the
    same numbers, with a third of the numpy calls.
    """
    if floor_release is not None:
        return _simulate_stepwise(route, settings, start, route_speed, offsets, factors,
                                  nominal, hold_course, target_position, target_velocity,
                                  release_distance, floors=floors, floor_exempt=floor_exempt,
                                  pass_astern=pass_astern, floor_release=floor_release)
    n_b = offsets.size
    steps = settings.steps
    fl = np.zeros(0) if floors is None else np.asarray(floors, dtype=float).reshape(-1)
    has_floor = np.isfinite(fl)
    fl = fl[has_floor]
    binding = np.broadcast_to(has_floor[has_floor], (n_b, fl.size)).copy()  # (B, F)
    if floor_exempt is not None:
        binding &= ~np.asarray(floor_exempt, dtype=bool)[:, None]
    raw = hold_course + offsets
    held = _apply_floors(raw, fl, binding) if binding.any() else raw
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
        clear_step = _clear_steps(route, settings, route_speed, position, nominal,
                                  target_position, target_velocity, release_distance, astern)
    _returns(route, settings, route_speed, state, position, rate, clear_step, raw, slow, fl,
             binding, memo)
    rate[steps] = rate[steps - 1]
    return Prediction(t=np.arange(steps + 1, dtype=float) * settings.time_step,
                      position=np.ascontiguousarray(position.transpose(2, 0, 1)),
                      course=np.ascontiguousarray(state[:, 0, :].T),
                      speed=np.ascontiguousarray(state[:, 1, :].T),
                      rate=np.ascontiguousarray(rate.T), clear_step=clear_step)


_SCALAR_STEPS = 5.0
"""Distinct returns to a route of one leg are stepped one by one in Python floats
while that takes at most this many times the steps of stepping them together with
numpy (a numpy step of all of them costs about as much as five steps of one)."""


def _lag(start: float, command: float, steps: int, time_constant: float, limit: float,
         dt: float, wrap: bool) -> tuple[list[float], list[float]]:
    """One first-order response to a constant command in Python floats, the arithmetic
    of :func:`_returns_together` (the course error wrapped with ``wrap``, the speed kept
    >= 0 without): the ``steps + 1`` values and the ``steps`` rates. A value that no
    longer changes is a fixed point of the step and is repeated."""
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
                 astern: BoolArray) -> IntArray:
    """``(B,)`` every behaviour's first step of the return to the route (T+1: never;
    0 for the nominal one) on its held motion ``position`` ``(T+1, 2, B)`` m: the first
    step at which every engaged target is past and clear (:func:`simulate`), tested
    for every behaviour and target over ``_CLEAR_BLOCK`` steps at a time."""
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
                         astern)
        hit = now.any(axis=0)
        clear_step[pending[hit]] = lo + np.argmax(now[:, hit], axis=0)
        pending = pending[~hit]
    return clear_step


def _clear_now(route: Route, settings: PlannerSettings, route_speed: float,
               position: FloatArray, target_position: FloatArray,
               target_velocity: FloatArray, release_distance: FloatArray,
               astern: BoolArray) -> BoolArray:
    """``(N, B)``: every engaged target past and clear of the behaviours at positions
    ``(N, 2, B)`` m (targets at ``(K, N, 2)``)."""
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


def _returns(route: Route, settings: PlannerSettings, route_speed: float, state: FloatArray,
             position: FloatArray, rate: FloatArray, clear_step: IntArray, held: FloatArray,
             slow: FloatArray, floors: FloatArray, binding: BoolArray,
             memo: ReturnMemo | None) -> None:
    """Replace the held motion (``state``, ``position``, ``rate`` of :func:`_held`) by
    the return to the route at route speed from every behaviour's ``clear_step`` on:
    the line-of-sight course (the held course ``held`` ``(B,)`` rad and the reduced
    speed ``slow`` ``(B,)`` m/s before the return), raised to the ``floors`` ``(F,)``
    rad that bind it (``binding`` ``(B, F)``).

    Behaviours that return at the same step with the same command and floors return
    alike; a return found in ``memo`` is taken from it; the distinct others are
    stepped each on its own in Python floats (:func:`_return_path`, and kept in
    ``memo``) while that is cheaper (``_SCALAR_STEPS``), else together with numpy
    from the first of their returns on, each held until its own."""
    steps = settings.steps
    rows = np.flatnonzero(clear_step < steps)
    if rows.size == 0:
        return
    paths: dict[tuple[object, ...], list[int]] = {}
    for b in rows.tolist():
        c = int(clear_step[b])
        bound = tuple(sorted(set(floors[binding[b]].tolist())))
        # the held motion before the return matters only after a held step
        key: tuple[object, ...] = (c, bound) if c == 0 else \
            (c, float(held[b]), float(slow[b]), bound)
        paths.setdefault(key, []).append(b)
    todo: dict[tuple[object, ...], list[int]] = {}
    for key, same in paths.items():
        known = None if memo is None else memo.get(key)
        if known is None:
            todo[key] = same
        else:
            _fill(state, position, rate, int(clear_step[same[0]]), same, known)
    if not todo:
        return
    # a step of one return in Python floats costs about a fifth of a numpy step of all
    firsts = [int(clear_step[same[0]]) for same in todo.values()]
    alone = sum(steps - c for c in firsts)
    if alone > _SCALAR_STEPS * (steps - min(firsts)) or route.n_legs != 1:
        _returns_together(route, settings, route_speed, state, position, rate, clear_step,
                          np.sort(np.concatenate([np.array(v) for v in todo.values()])),
                          held, slow, floors, binding)
        return
    for key, same in todo.items():
        b = same[0]
        c = int(clear_step[b])
        values = tuple(np.array(v) for v in _return_path(
            route, settings, route_speed, c, float(state[c, 0, b]), float(state[c, 1, b]),
            float(position[c, 0, b]), float(position[c, 1, b]), floors[binding[b]].tolist()))
        _fill(state, position, rate, c, same, values)
        if memo is not None:
            memo[key] = values


def _fill(state: FloatArray, position: FloatArray, rate: FloatArray, first: int,
          rows: list[int], values: tuple[FloatArray, ...]) -> None:
    """Write one return (:func:`_return_path`'s course, speed, north, east and rates,
    from step ``first``) into the behaviours ``rows``."""
    chi, u, north, east, r = (v[:, None] for v in values)
    state[first + 1:, 0, rows] = chi
    state[first + 1:, 1, rows] = u
    position[first + 1:, 0, rows] = north
    position[first + 1:, 1, rows] = east
    rate[first:first + r.shape[0], rows] = r


def _return_path(route: Route, settings: PlannerSettings, route_speed: float, first: int,
                 chi: float, u: float, north: float, east: float,
                 floors: list[float]) -> tuple[list[float], ...]:
    """One behaviour's return to a route of one leg from step ``first`` (course rad, speed m/s,
    position m there; the rule-17(c) ``floors`` that bind it, rad) in Python floats,
    the arithmetic of :func:`_returns_together` (the transcendental functions numpy's,
    on one-element arrays): course, speed, north and east after every step and the
    rates of turn."""
    dt, steps = settings.time_step, settings.steps
    tc, tu = settings.course_time_constant, settings.speed_time_constant
    r_max, a_max = settings.turn_rate, settings.acceleration
    lookahead, intercept = settings.lookahead, settings.max_intercept
    pi, two_pi = np.pi, 2.0 * np.pi
    d0, d1 = (float(x) for x in route.leg_direction(0))
    s0, s1 = (float(x) for x in route.leg_start(0))
    leg_course = float(route.courses[0])
    buf = np.empty(1)
    out: tuple[list[float], ...] = ([], [], [], [], [])
    chis, us, norths, easts, rates = out
    for _ in range(first, steps):
        # Route.los_course on the one leg
        buf[0] = (d0 * (east - s1) - d1 * (north - s0)) / lookahead
        np.arctan(buf, out=buf)
        off = float(buf[0])
        off = off if off >= -intercept else -intercept
        off = off if off <= intercept else intercept
        cmd = leg_course - off
        if floors:
            # _apply_floors for one row
            raise_by = 0.0
            for f in floors:
                below = -((cmd - f + pi) % two_pi - pi)
                below = below if below >= 0.0 else 0.0
                raise_by = below if below >= raise_by else raise_by
            cmd = cmd + raise_by
        r = ((cmd - chi + pi) % two_pi - pi) / tc
        r = r if r >= -r_max else -r_max
        r = r if r <= r_max else r_max
        du = (route_speed - u) / tu
        du = du if du >= -a_max else -a_max
        du = du if du <= a_max else a_max
        chi = chi + r * dt
        u = u + du * dt
        u = u if u >= 0.0 else 0.0
        buf[0] = chi
        np.cos(buf, out=buf)
        north = north + u * float(buf[0]) * dt
        buf[0] = chi
        np.sin(buf, out=buf)
        east = east + u * float(buf[0]) * dt
        chis.append(chi)
        us.append(u)
        norths.append(north)
        easts.append(east)
        rates.append(r)
    return out


def _returns_together(route: Route, settings: PlannerSettings, route_speed: float,
                      state: FloatArray, position: FloatArray, rate: FloatArray,
                      clear_step: IntArray, rows: IntArray, held: FloatArray,
                      slow: FloatArray, floors: FloatArray, binding: BoolArray) -> None:
    """:func:`_returns` of the behaviours ``rows`` stepped together with numpy from the
    first return on, those that return later held until theirs (to the last bit the
    held motion): the arithmetic of the step-at-a-time prediction, each numpy call
    into a preallocated array."""
    dt, steps = settings.time_step, settings.steps
    tc, tu = settings.course_time_constant, settings.speed_time_constant
    r_max, a_max = settings.turn_rate, settings.acceleration
    lookahead, intercept = settings.lookahead, settings.max_intercept
    first = clear_step[rows]
    n0, last = int(first.min()), int(first.max())
    bind = binding[rows]
    raise_floors = _floor_raiser(floors, bind) if bool(bind.any()) else None
    n_r = rows.size
    chi, u = np.empty((steps + 1, n_r)), np.empty((steps + 1, n_r))
    north, east = np.empty((steps + 1, n_r)), np.empty((steps + 1, n_r))
    r = np.empty((steps + 1, n_r))
    chi[n0], u[n0] = state[n0, 0, rows], state[n0, 1, rows]
    north[n0], east[n0] = position[n0, 0, rows], position[n0, 1, rows]
    waiting = np.arange(steps)[:, None] < first[None, :]  # (T, R): still held
    u_cmd = np.where(waiting, slow[rows][None, :], route_speed)
    held_r = held[rows]
    cmd, work, du = np.empty(n_r), np.empty(n_r), np.empty(n_r)
    one_leg = route.n_legs == 1
    d0, d1 = route.leg_direction(0)
    s0, s1 = route.leg_start(0)
    leg_course = route.courses[0]
    pi, two_pi = np.pi, 2.0 * np.pi
    sub, add, mul, div = np.subtract, np.add, np.multiply, np.divide
    high, low = np.minimum, np.maximum
    for n in range(n0, steps):
        chi_n, u_n, north_n, east_n = chi[n], u[n], north[n], east[n]
        chi_1, u_1, r_n = chi[n + 1], u[n + 1], r[n]
        # the line of sight (Route.los_course)
        if one_leg:
            sub(east_n, s1, out=cmd)
            mul(d0, cmd, out=cmd)
            sub(north_n, s0, out=work)
            mul(d1, work, out=work)
            sub(cmd, work, out=cmd)
            div(cmd, lookahead, out=cmd)
            np.arctan(cmd, out=cmd)
            low(cmd, -intercept, out=cmd)
            high(cmd, intercept, out=cmd)
            sub(leg_course, cmd, out=cmd)
        else:
            route.los_course_ne(north_n, east_n, lookahead, intercept, out=cmd)
        if n < last:
            np.copyto(cmd, held_r, where=waiting[n])
        if raise_floors is not None:
            raise_floors(cmd)
        # the response: course error wrapped, rate and acceleration limited
        sub(cmd, chi_n, out=r_n)
        add(r_n, pi, out=r_n)
        np.remainder(r_n, two_pi, out=r_n)
        sub(r_n, pi, out=r_n)
        div(r_n, tc, out=r_n)
        low(r_n, -r_max, out=r_n)
        high(r_n, r_max, out=r_n)
        mul(r_n, dt, out=work)
        add(chi_n, work, out=chi_1)
        sub(u_cmd[n], u_n, out=du)
        div(du, tu, out=du)
        low(du, -a_max, out=du)
        high(du, a_max, out=du)
        mul(du, dt, out=du)
        add(u_n, du, out=u_1)
        low(u_1, 0.0, out=u_1)
        np.cos(chi_1, out=work)
        mul(u_1, work, out=work)
        mul(work, dt, out=work)
        add(north_n, work, out=north[n + 1])
        np.sin(chi_1, out=work)
        mul(u_1, work, out=work)
        mul(work, dt, out=work)
        add(east_n, work, out=east[n + 1])
    state[n0 + 1:, 0, rows] = chi[n0 + 1:]
    state[n0 + 1:, 1, rows] = u[n0 + 1:]
    position[n0 + 1:, 0, rows] = north[n0 + 1:]
    position[n0 + 1:, 1, rows] = east[n0 + 1:]
    rate[n0:steps, rows] = r[n0:steps]


def _simulate_stepwise(route: Route, settings: PlannerSettings, start: OwnStart,
                       route_speed: float, offsets: FloatArray, factors: FloatArray,
                       nominal: BoolArray, hold_course: float, target_position: FloatArray,
                       target_velocity: FloatArray, release_distance: FloatArray,
                       floors: FloatArray | None = None,
                       floor_exempt: BoolArray | None = None,
                       pass_astern: BoolArray | None = None,
                       floor_release: FloatArray | None = None) -> Prediction:
    """:func:`simulate` one prediction step at a time for every behaviour (the floors
    lifting along the prediction with ``floor_release``)."""
    dt = settings.time_step
    steps = settings.steps
    n_b = offsets.size
    pos = np.empty((n_b, steps + 1, 2))
    course = np.empty((n_b, steps + 1))
    speed = np.empty((n_b, steps + 1))
    rate = np.zeros((n_b, steps + 1))
    pos[:, 0, 0] = start.north
    pos[:, 0, 1] = start.east
    chi = np.full(n_b, start.course)
    u = np.full(n_b, max(start.speed, 0.0))
    course[:, 0] = chi
    speed[:, 0] = u
    clear = nominal.copy()
    clear_step = np.where(clear, 0, steps + 1).astype(np.int64)
    held = hold_course + offsets
    slow = factors * route_speed
    n_k = target_position.shape[0]
    tc, tu = settings.course_time_constant, settings.speed_time_constant
    r_max, a_max = settings.turn_rate, settings.acceleration
    tn = target_position[..., 0].T.copy() if n_k else np.zeros((steps + 1, 0))  # (T+1, K)
    te = target_position[..., 1].T.copy() if n_k else np.zeros((steps + 1, 0))
    vn, ve = target_velocity[:, 0], target_velocity[:, 1]
    release2 = release_distance ** 2
    north = np.full(n_b, start.north)
    east = np.full(n_b, start.east)
    u_clear = np.full(n_b, route_speed)
    astern = (np.zeros(n_k, dtype=bool) if pass_astern is None
              else np.asarray(pass_astern, dtype=bool).reshape(n_k))
    fl = np.zeros(0) if floors is None else np.asarray(floors, dtype=float).reshape(-1)
    has_floor = np.isfinite(fl)
    if floor_release is not None and fl.size != n_k:
        raise ValueError(f"floors: one per engaged target ({n_k}) with floor_release, "
                         f"got {fl.size}")
    binding = np.broadcast_to(has_floor, (n_b, fl.size)).copy()  # (B, K) floor holds
    if floor_release is None:
        fl = fl[has_floor]
        binding = binding[:, has_floor]
    exempt = np.zeros(n_b, dtype=bool) if floor_exempt is None else np.asarray(floor_exempt)
    binding &= ~exempt[:, None]
    floor_far = np.zeros(n_k) if floor_release is None else \
        np.broadcast_to(np.asarray(floor_release, dtype=float), (n_k,))
    for n in range(steps):
        pos[:, n, 0] = north
        pos[:, n, 1] = east
        los = route.los_course(pos[:, n, :], settings.lookahead, settings.max_intercept)
        if not clear.all():
            if n_k:
                # past and clear: beyond the release distance, and the range would
                # keep opening if own ship resumed the route now
                dn = tn[n][None, :] - north[:, None]
                de = te[n][None, :] - east[:, None]
                wn = vn[None, :] - (route_speed * np.cos(los))[:, None]
                we = ve[None, :] - (route_speed * np.sin(los))[:, None]
                dot = dn * wn + de * we
                ok = (dot > 0.0) & (dn * dn + de * de > release2[None, :])
                if astern.any():
                    # the straight return's CPA: beyond the release distance, with
                    # own ship astern of the target there
                    w2 = np.maximum(wn * wn + we * we, 1e-12)
                    t_cpa = np.maximum(-dot / w2, 0.0)
                    cn, ce = dn + wn * t_cpa, de + we * t_cpa
                    behind = (cn * vn[None, :] + ce * ve[None, :] > 0.0) \
                        & (cn * cn + ce * ce > release2[None, :])
                    ok |= behind & astern[None, :]
                now = ok.all(axis=1) & ~clear
            else:
                now = ~clear
            clear_step[now] = n
            clear |= now
            cmd = np.where(clear, los, held)
            u_cmd = np.where(clear, u_clear, slow)
        else:
            cmd, u_cmd = los, u_clear
        if floor_release is not None and binding.any():
            binding &= ~floor_released(tn[n][None, :] - north[:, None],
                                       te[n][None, :] - east[:, None], vn, ve,
                                       u * np.cos(chi), u * np.sin(chi),
                                       route_speed * np.cos(los), route_speed * np.sin(los),
                                       floor_far)
        if binding.any():
            cmd = _apply_floors(cmd, fl, binding)
        err = (cmd - chi + np.pi) % (2.0 * np.pi) - np.pi
        r = np.minimum(np.maximum(err / tc, -r_max), r_max)
        du = np.minimum(np.maximum((u_cmd - u) / tu, -a_max), a_max)
        chi = chi + r * dt
        u = np.maximum(u + du * dt, 0.0)
        rate[:, n] = r
        north = north + u * np.cos(chi) * dt
        east = east + u * np.sin(chi) * dt
        course[:, n + 1] = chi
        speed[:, n + 1] = u
    pos[:, steps, 0] = north
    pos[:, steps, 1] = east
    rate[:, steps] = rate[:, steps - 1]
    return Prediction(t=np.arange(steps + 1, dtype=float) * dt, position=pos, course=course,
                      speed=speed, rate=rate, clear_step=clear_step)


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


def _floor_raiser(floors: FloatArray, binding: BoolArray) -> Callable[[FloatArray], None]:
    """:func:`_apply_floors` in place on commands ``(B,)`` for fixed ``floors`` and
    ``binding`` ``(B, F)``, the same numbers with fewer numpy calls when there is one
    floor (``-below`` is ``pi - (... % 2 pi)``, exactly)."""
    # the same floor twice (hypotheses of one target) raises the command once
    _, first = np.unique(floors, return_index=True)
    keep = np.sort(first)
    if all(np.array_equal(binding[:, j], binding[:, keep[0]]) for j in range(floors.size)):
        floors, binding = floors[keep], binding[:, keep]
    if floors.size != 1:
        def general(cmd: FloatArray) -> None:
            cmd[...] = _apply_floors(cmd, floors, binding)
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


def _apply_floors(cmd: FloatArray, floors: FloatArray, binding: BoolArray) -> FloatArray:
    """Raise the commands ``(B,)`` to the rule-17(c) floors ``(K,)`` where ``binding``
    ``(B, K)`` (the floor is finite and still holds for that behaviour)."""
    # how far to port of each floor the command is (<= 0: not below it)
    below = (cmd[:, None] - np.where(binding, floors[None, :], 0.0) + np.pi) \
        % (2.0 * np.pi) - np.pi
    raise_by = np.where(binding, np.maximum(-below, 0.0), 0.0).max(axis=1)
    return np.asarray(cmd + raise_by, dtype=float)


def select(pred: Prediction, rows: slice) -> Prediction:
    """The behaviours ``rows`` of a prediction."""
    return Prediction(t=pred.t, position=pred.position[rows], course=pred.course[rows],
                      speed=pred.speed[rows], rate=pred.rate[rows],
                      clear_step=pred.clear_step[rows])


def take(pred: Prediction, rows: NDArray[np.intp]) -> Prediction:
    """The behaviours ``rows`` (indices) of a prediction."""
    return Prediction(t=pred.t, position=pred.position[rows], course=pred.course[rows],
                      speed=pred.speed[rows], rate=pred.rate[rows],
                      clear_step=pred.clear_step[rows])
