"""Plain geometry of ship domains: point tests, distances, clearances (numpy only).

These functions do not use the algebra of Theorem B.1: the brute-force overlap test
checks the algebraic conditions in the tests, and the clearances are the metrics of
the simulator.

Clearance of two elliptic disks (:func:`ellipse_clearance`), in m:

- separate disks: the minimum distance between them (the closest points lie on
  the boundaries);
- overlapping disks: minus the depth of the deepest boundary point, i.e.
  ``min(min_{p in dB} sd_A(p), min_{q in dA} sd_B(q))`` with ``sd`` the signed
  distance (negative inside). This is continuous (0 when touching) and negative
  whenever the disks overlap, including containment; it is not the minimum
  translation that would separate them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vesselmpc.colav.ellipse import EllipticDisk, exact_separate
from vesselmpc.conventions import BoolArray, FloatArray

_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


class OverlapCheck(NamedTuple):
    """Result of :func:`brute_force_overlap`.

    Attributes:
        overlap: the disks share interior points (or one contains the other).
        margin: min over both boundaries of the other disk's ``(xi/a)^2 + (eta/b)^2 - 1``
            (dimensionless, negative when a boundary enters the other disk).
    """

    overlap: BoolArray
    margin: FloatArray


def _flat_disks(*disks: EllipticDisk) -> tuple[tuple[int, ...], list[EllipticDisk]]:
    """Broadcast all fields of the disks together and flatten them to ``(m, 1)``."""
    fields = np.broadcast_arrays(*(np.asarray(v, dtype=float) for d in disks for v in d))
    shape = fields[0].shape
    flat = [f.reshape(-1, 1) for f in fields]
    return shape, [EllipticDisk(*flat[5 * i:5 * i + 5]) for i in range(len(disks))]


def body_coordinates(disk: EllipticDisk, north: ArrayLike,
                     east: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Coordinates (m) of points along the disk's major axis (forward) and to starboard."""
    c, s = np.cos(disk.psi), np.sin(disk.psi)
    dn = np.asarray(north, dtype=float) - disk.north
    de = np.asarray(east, dtype=float) - disk.east
    return c * dn + s * de, -s * dn + c * de


def quadratic_form(disk: EllipticDisk, north: ArrayLike, east: ArrayLike) -> FloatArray:
    """``(xi/a)^2 + (eta/b)^2`` of points: below 1 inside the disk, 1 on its boundary."""
    xi, eta = body_coordinates(disk, north, east)
    return np.asarray((xi / disk.semi_major) ** 2 + (eta / disk.semi_minor) ** 2)


def boundary_points(disk: EllipticDisk, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Boundary points ``(north, east)`` (m) at parameter ``theta`` (rad, 0 = bow)."""
    th = np.asarray(theta, dtype=float)
    xi, eta = disk.semi_major * np.cos(th), disk.semi_minor * np.sin(th)
    c, s = np.cos(disk.psi), np.sin(disk.psi)
    return disk.north + c * xi - s * eta, disk.east + s * xi + c * eta


def signed_distance(disk: EllipticDisk, north: ArrayLike, east: ArrayLike,
                    max_iter: int = 100) -> FloatArray:
    """Signed Euclidean distance (m) of points to the disk boundary, negative inside.

    Closest point by Newton's method on the secular equation
    ``F(t) = (e0 y0 / (t + e0^2))^2 + (e1 y1 / (t + e1^2))^2 - 1`` (D. Eberly, "Distance
    from a point to an ellipse"), started where ``F >= 0``: ``F`` is convex and
    decreasing there, so the iterates increase monotonically to the root.
    """
    xi, eta = body_coordinates(disk, north, east)
    a = np.broadcast_to(np.asarray(disk.semi_major, dtype=float), xi.shape)
    b = np.broadcast_to(np.asarray(disk.semi_minor, dtype=float), xi.shape)
    swap = b > a
    e0, e1 = np.where(swap, b, a), np.where(swap, a, b)
    y0 = np.abs(np.where(swap, eta, xi))
    y1 = np.abs(np.where(swap, xi, eta))
    inside = (y0 / e0) ** 2 + (y1 / e1) ** 2 < 1.0
    spread = e0 * e0 - e1 * e1
    # on the major axis inside the evolute (and at the centre): the closest point is
    # off the axis and the secular equation has no root right of its pole
    special = (y1 == 0.0) & (e0 * y0 <= spread)
    # Newton in u = t + e1^2 (no cancellation near the pole t = -e1^2), iterating only
    # on the points not yet converged (|F| tiny: the candidate lies on the ellipse)
    u_flat = np.where(special, 1.0, np.maximum(e1 * y1, e0 * y0 - spread)).reshape(-1)
    fe0, fe1, fy0, fy1 = (np.broadcast_to(v, xi.shape).reshape(-1) for v in (e0, e1, y0, y1))
    fsp = np.broadcast_to(spread, xi.shape).reshape(-1)
    active = np.flatnonzero(~special.reshape(-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(max_iter):
            if active.size == 0:
                break
            ua, sa = u_flat[active], fsp[active]
            r0 = fe0[active] * fy0[active] / (ua + sa)
            r1 = fe1[active] * fy1[active] / ua
            f = r0 * r0 + r1 * r1 - 1.0
            df = -2.0 * (r0 * r0 / (ua + sa) + r1 * r1 / ua)
            done = (np.abs(f) <= 1e-13) | ~(df < 0.0)
            u_flat[active] = np.where(done, ua, ua - f / df)
            active = active[~done]
        u = u_flat.reshape(xi.shape)
        x0 = e0 * e0 * y0 / (u + spread)
        x1 = e1 * y1 * (e1 / u)
        x0_special = np.where(spread > 0.0, e0 * e0 * y0 / np.where(spread > 0, spread, 1.0),
                              0.0)
    x0 = np.where(special, x0_special, x0)
    x1 = np.where(special, e1 * np.sqrt(np.clip(1.0 - (x0 / e0) ** 2, 0.0, None)), x1)
    dist = np.hypot(y0 - x0, y1 - x1)
    return np.asarray(np.where(inside, -dist, dist))


def _refined_min(f: Callable[[FloatArray], FloatArray], m: int, n_samples: int,
                 refine_iters: int, n_candidates: int = 2) -> FloatArray:
    """Minimum over ``theta`` in [0, 2 pi) of ``f(theta)`` for ``m`` rows: sampling on a
    grid, then golden-section search around the ``n_candidates`` lowest local minima.

    ``f`` maps a ``(m, k)`` array of parameters to ``(m, k)`` values.
    """
    h = 2.0 * np.pi / n_samples
    theta = np.broadcast_to(np.arange(n_samples) * h, (m, n_samples))
    values = f(theta)
    local = (values <= np.roll(values, 1, axis=1)) & (values <= np.roll(values, -1, axis=1))
    ranked = np.argsort(np.where(local, values, np.inf), axis=1)[:, :n_candidates]
    best = np.min(values, axis=1)
    lo = ranked * h - h
    hi = ranked * h + h
    x1 = hi - _GOLDEN * (hi - lo)
    x2 = lo + _GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(refine_iters):
        left = f1 < f2  # the minimum is in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        new_x = np.where(left, hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo))
        f_new = f(new_x)
        x1, x2 = np.where(left, new_x, x2), np.where(left, x1, new_x)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
    return np.asarray(np.minimum(best, np.min(np.minimum(f1, f2), axis=1)))


def brute_force_overlap(disk_a: EllipticDisk, disk_b: EllipticDisk, n_samples: int = 720,
                        refine_iters: int = 40) -> OverlapCheck:
    """Geometric overlap test: does a boundary enter the other disk, or a centre lie inside?

    Dense sampling of both boundaries plus local refinement; for reference use
    (tests), independent of the characteristic polynomial.
    """
    shape, (da, db) = _flat_disks(disk_a, disk_b)
    m = da.north.shape[0]

    def b_in_a(theta: FloatArray) -> FloatArray:
        return quadratic_form(da, *boundary_points(db, theta)) - 1.0

    def a_in_b(theta: FloatArray) -> FloatArray:
        return quadratic_form(db, *boundary_points(da, theta)) - 1.0

    margin = np.minimum(_refined_min(b_in_a, m, n_samples, refine_iters),
                        _refined_min(a_in_b, m, n_samples, refine_iters))
    centres = ((quadratic_form(da, db.north, db.east) < 1.0)
               | (quadratic_form(db, da.north, da.east) < 1.0)).reshape(-1)
    overlap = (margin < 0.0) | centres
    return OverlapCheck(overlap.reshape(shape), margin.reshape(shape))


def ellipse_clearance(disk_a: EllipticDisk, disk_b: EllipticDisk, n_samples: int = 64,
                      refine_iters: int = 30) -> FloatArray:
    """Clearance (m) of two elliptic disks, elementwise: see the module docstring.

    Separate pairs (by the exact test) need one boundary scan, overlapping ones two.
    """
    shape, (da, db) = _flat_disks(disk_a, disk_b)
    m = da.north.shape[0]
    separate = exact_separate(EllipticDisk(*(v[:, 0] for v in da)),
                              EllipticDisk(*(v[:, 0] for v in db)))

    def scan(inner: EllipticDisk, outer: EllipticDisk, rows: NDArray[np.intp]) -> FloatArray:
        i = EllipticDisk(*(v[rows] for v in inner))
        o = EllipticDisk(*(v[rows] for v in outer))
        return _refined_min(lambda th: signed_distance(i, *boundary_points(o, th)),
                            rows.size, n_samples, refine_iters)

    rows_all = np.arange(m)
    if m == 0:
        return np.empty(shape)
    out = scan(da, db, rows_all)
    over = rows_all[~separate]
    if over.size:
        out[over] = np.minimum(out[over], scan(db, da, over))
    return out.reshape(shape)


def circle_clearance(own_positions: ArrayLike, target_positions: ArrayLike,
                     safety_radius: ArrayLike) -> FloatArray:
    """Centre distance minus the safety radius R of (7.2)-(7.3) (m), over ``(..., 2)``.

    For two circular domains of radii ``r1, r2`` pass ``safety_radius = r1 + r2``.
    """
    d = np.asarray(target_positions, dtype=float) - np.asarray(own_positions, dtype=float)
    return np.asarray(np.hypot(d[..., 0], d[..., 1]) - np.asarray(safety_radius, dtype=float))
