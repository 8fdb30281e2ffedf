"""What a live step leaves behind: its line of ``steps.jsonl`` and the latency figures.

``vesselmpc sil`` reads the lines back into a run's record
(:mod:`vesselmpc.live.sil_record`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray


def percentiles_ms(values: Any) -> dict[str, float | None]:
    """``{median, p99, max}`` of times in s, in ms (None without any)."""
    data = np.asarray(list(values), dtype=float)
    if data.size == 0:
        return {"median": None, "p99": None, "max": None}
    return {"median": float(np.median(data)) * 1e3,
            "p99": float(np.percentile(data, 99)) * 1e3, "max": float(data.max()) * 1e3}


def step_row(k: int, t: float, state: FloatArray | None, tau: FloatArray, status: str,
             control: ControlStep | None, latency: float, late: bool,
             phases: dict[str, float], x_ref: FloatArray) -> dict[str, Any]:
    """One line of ``steps.jsonl``: step ``k`` at ``t`` (s), the measured ``state``, the
    command ``tau``, its ``status``, the reference ``x_ref``, the solver's figures and
    plan (``control``); ``latency`` (fix arrival to command sent, s) and its ``phases``
    (s): ``wake`` (fix arrival to the step's start), ``snapshot`` (the readings and
    tracks), ``controller`` (planner hand-over and NMPC), ``send`` (the sentences made
    and sent); ``late``: a deadline miss."""
    row: dict[str, Any] = {"k": k, "t": t, "status": status, "tau": [float(v) for v in tau],
                           "latency": latency, "phases": phases, "late": late,
                           "x": None if state is None else state.tolist(),
                           "x_ref": np.asarray(x_ref).tolist()}
    if control is not None:
        sol = control.solution
        row.update(b_hat=control.b_hat.tolist(), solve_time=sol.solve_time,
                   step_time=control.step_time, solver_status=int(sol.status),
                   iterations=int(sol.iterations), fallback=control.fallback,
                   rescued=control.rescued, last_resort=control.last_resort,
                   boxed_in=control.boxed_in, qp_failures=control.qp_failures,
                   rescue_timeout=control.rescue_timeout,
                   bound_violation=control.bound_violation,
                   constraint_slack=sol.constraint_slack,
                   predicted_x=sol.X[:, :6].tolist(), predicted_u=sol.U.tolist())
    return row
