"""The behaviours' returns to the route (rule 8(d)): from every behaviour's first step
of the return on, its held motion replaced by the line-of-sight return at route
speed (:func:`step_returns`, called by :func:`vesselmpc.planning.prediction.simulate`),
each distinct return stepped once, alone in Python floats or together with numpy,
to the last bit the arithmetic of the step-at-a-time prediction."""

from __future__ import annotations

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, IntArray
from vesselmpc.planning.floors import floor_raiser
from vesselmpc.planning.predicted_paths import ReturnMemo
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

_SCALAR_STEPS = 5.0
"""Distinct returns to a route of one leg are stepped one by one in Python floats
while that takes at most this many times the steps of stepping them together with
numpy (a numpy step of all of them costs about as much as five steps of one)."""


def step_returns(route: Route, settings: PlannerSettings, route_speed: float,
                 state: FloatArray, position: FloatArray, rate: FloatArray,
                 clear_step: IntArray, held: FloatArray, slow: FloatArray, floors: FloatArray,
                 binding: BoolArray, memo: ReturnMemo | None) -> None:
    """Replace the held motion (``state``, ``position``, ``rate``: every behaviour held
    over the whole horizon) by the return to the route at route speed from every
    behaviour's ``clear_step`` on: the line-of-sight course (the held course ``held``
    ``(B,)`` rad and the reduced speed ``slow`` ``(B,)`` m/s before the return), raised
    to the ``floors`` ``(F,)`` rad that bind it (``binding`` ``(B, F)``).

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
            # apply_floors for one row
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
    """:func:`step_returns` of the behaviours ``rows`` stepped together with numpy from the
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
    raise_floors = floor_raiser(floors, bind) if bool(bind.any()) else None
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
