"""The time grid and the straight target tracks of the hand-built seamanship records."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np

from vesselmpc.sim.recording import TargetInfo

DT = 0.5
T = np.arange(0.0, 1500.0 + 1e-9, DT)
U = 5.0  # m/s


def straight(north: float, east: float, course: float, speed: float) -> np.ndarray:
    """Target rows ``[north, east, v_north, v_east, heading]`` on :data:`T` at constant
    velocity from ``(north, east)`` (m), ``course`` (rad), ``speed`` (m/s)."""
    vn, ve = speed * math.cos(course), speed * math.sin(course)
    return np.stack([north + vn * T, east + ve * T, np.full(T.size, vn), np.full(T.size, ve),
                     np.full(T.size, course)], axis=-1)


def own_states(knots: list[tuple[float, float]], speed: Any = U) -> np.ndarray:
    """``(n, 6)`` own states at ``speed`` (m/s, scalar or per sample) with the heading
    (deg) interpolated between ``(t, deg)`` knots; r is its derivative."""
    psi = np.radians(np.interp(T, [k[0] for k in knots], [k[1] for k in knots]))
    u = np.broadcast_to(np.asarray(speed, dtype=float), T.shape)
    vn, ve = u * np.cos(psi), u * np.sin(psi)
    x = np.zeros((T.size, 6))
    x[:, 0] = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * DT)])
    x[:, 1] = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * DT)])
    x[:, 2], x[:, 3], x[:, 5] = psi, u, np.gradient(psi, T)
    return x


def record(x: np.ndarray, targets: list[np.ndarray], labels: dict[str, list[tuple[float, str]]],
           last_resort: np.ndarray | None = None) -> Any:
    every = slice(None, None, 10)
    n = T[every].size
    route = [[-1e6, 0.0], [1e6, 0.0]]
    return SimpleNamespace(
        t=T[every], x=x[every], x_ref=x[every], fine_t=T, fine_x=x,
        targets_fine=np.array(targets),
        targets=[TargetInfo(id=f"T{i + 1}", length=32.0, beam=9.0) for i in range(len(targets))],
        n_targets=len(targets), situation_history=labels,
        last_resort=np.zeros(n, dtype=bool) if last_resort is None else last_resort,
        scenario={"controller": {"envelope": {"max_rate_of_turn_deg_s": 2.0}}},
        planner={"route": route, "route_speed": U})


def head_on(tcpa: float = 900.0) -> np.ndarray:
    """A head-on target dead ahead, heading south, meeting own ship at ``tcpa`` (s)."""
    return straight(2 * U * tcpa, 0.0, math.pi, U)
