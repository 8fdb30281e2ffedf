"""The behaviours' prediction as it was before the fast path (main at b087788): every
behaviour stepped one prediction step at a time, kept verbatim as the oracle of
``tests/planning/test_prediction_fast.py``: :func:`vesselmpc.planning.prediction.simulate`
must give exactly these numbers."""

from __future__ import annotations

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray
from vesselmpc.planning.predicted_paths import OwnStart, Prediction
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings


def simulate(route: Route, settings: PlannerSettings, start: OwnStart, route_speed: float,
             offsets: FloatArray, factors: FloatArray, nominal: BoolArray, hold_course: float,
             target_position: FloatArray, target_velocity: FloatArray,
             release_distance: FloatArray, floors: FloatArray | None = None,
             floor_exempt: BoolArray | None = None,
             pass_astern: BoolArray | None = None,
             cpa_past: BoolArray | None = None,
             floor_release: FloatArray | None = None) -> Prediction:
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
    """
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
    past = (np.zeros(n_k, dtype=bool) if cpa_past is None
            else np.asarray(cpa_past, dtype=bool).reshape(n_k))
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
                if past.any():
                    # ... and opening on the held course too: the CPA is past
                    hn = vn[None, :] - (u * np.cos(chi))[:, None]
                    he = ve[None, :] - (u * np.sin(chi))[:, None]
                    ok &= (dn * hn + de * he > 0.0) | ~past[None, :]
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


def _apply_floors(cmd: FloatArray, floors: FloatArray, binding: BoolArray) -> FloatArray:
    """Raise the commands ``(B,)`` to the rule-17(c) floors ``(K,)`` where ``binding``
    ``(B, K)`` (the floor is finite and still holds for that behaviour)."""
    # how far to port of each floor the command is (<= 0: not below it)
    below = (cmd[:, None] - np.where(binding, floors[None, :], 0.0) + np.pi) \
        % (2.0 * np.pi) - np.pi
    raise_by = np.where(binding, np.maximum(-below, 0.0), 0.0).max(axis=1)
    return np.asarray(cmd + raise_by, dtype=float)
