"""A vessel's top speed: the steady surge speed at its largest surge force (m/s)."""

from __future__ import annotations

import math

import numpy as np

from vesselmpc.conventions import KNOT
from vesselmpc.models.parameters import DiagonalParameters, FullParameters, VesselSpec


def steady_surge_speed(dynamics: DiagonalParameters | FullParameters, force: float) -> float:
    """The straight-line surge speed (m/s) at which the surge damping equals ``force`` (N).

    Straight ahead (v = r = 0) the Coriolis terms vanish and the surge equation reads
    ``force = d11 u`` (diagonal) or ``force = -(X_u u + X_|u|u u^2 + X_uuu u^3)`` (full,
    u > 0). ``inf`` when the damping never reaches ``force``; 0 for ``force <= 0``.
    """
    if force <= 0.0:
        return 0.0
    if isinstance(dynamics, DiagonalParameters):
        return force / dynamics.d11
    # -X_uuu u^3 - X_uu u^2 - X_u u - force = 0, smallest positive real root
    roots = np.roots([-dynamics.X_uuu, -dynamics.X_uu, -dynamics.X_u, -force])
    speeds = [float(r.real) for r in roots if abs(r.imag) < 1e-9 * max(1.0, abs(r)) and r.real > 0]
    return min(speeds) if speeds else math.inf


def top_speed(spec: VesselSpec, tau_u_max: float | None = None) -> float:
    """The vessel's top speed (m/s): the steady surge speed at ``tau_u_max`` (N; default:
    the vessel's own ``limits.tau_u_max``)."""
    force = spec.limits.tau_u_max if tau_u_max is None else tau_u_max
    return steady_surge_speed(spec.dynamics, force)


def too_fast(speed: float, top: float, vessel: str, limit: str = "") -> str | None:
    """The problem of a speed (m/s) above a vessel's top speed ``top`` (m/s), naming m/s
    and what the number would be as knots; None when it is not above. ``limit``: what
    sets the top speed when not the vessel's own force, e.g. ``"at controller.limits.
    tau_u_max = 1e+05 N"``."""
    if not speed > top * (1.0 + 1e-9):
        return None
    at = f" {limit}" if limit else ""
    return (f"{speed:g} m/s is above the top speed of {vessel} ({top:.3g} m/s{at}); speeds "
            f"are in m/s ({speed:g} kn would be {speed * KNOT:.3g} m/s)")
