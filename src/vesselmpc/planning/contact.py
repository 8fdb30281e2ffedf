"""Domain contact distances for the planner's predictions (vectorised).

Circles touch at ``R_own + R_target + D_s``. For ellipses the planner uses the sum of
the two radii along the line of centres, ``r(theta) = a b / sqrt((b cos theta)^2 +
(a sin theta)^2)`` with ``theta`` the angle between that line and each ship's heading,
plus ``D_s``: exact for ships abeam or end-on, and a close approximation otherwise
(the NMPC keeps the exact test of section 7.1.2). The preferred passing distance
adds the planner's ``pass_margin`` to it.

With the robust formulation on (``[collision.robust]``), the contact distance of every
target at prediction time ``t`` grows by the same margin the NMPC's hard domains grow
by (:meth:`vesselmpc.planning.robust.RobustMargin.margin`, a multiple of the
prediction's position standard deviation, capped): the planner then scores a pass that
the NMPC's tightened constraint would reject as a contact, so that the plan and the
constraint agree (see docs/theory.md, robust tightening).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vesselmpc.conventions import FloatArray


@dataclass(frozen=True)
class DomainSet:
    """Domains of own ship and ``K`` targets (m); ``own_axes``/``axes`` for ellipses."""

    ellipse: bool
    own_radius: float
    own_axes: tuple[float, float]
    radii: FloatArray
    axes: FloatArray
    safety_distance: float
    margin: FloatArray | None = field(default=None)
    """Growth of every contact distance per prediction step ``(T,)`` m (None: none)."""

    def take(self, index: NDArray[np.int64]) -> DomainSet:
        """The domains of the targets ``index`` (one per predicted hypothesis)."""
        return DomainSet(ellipse=self.ellipse, own_radius=self.own_radius,
                         own_axes=self.own_axes, radii=self.radii[index],
                         axes=self.axes[index], safety_distance=self.safety_distance,
                         margin=self.margin)

    def with_target(self, radius: float, axes: tuple[float, float]) -> DomainSet:
        """These domains and one more target's (radius, or semi-axes for ellipses, m)."""
        return DomainSet(ellipse=self.ellipse, own_radius=self.own_radius,
                         own_axes=self.own_axes, radii=np.append(self.radii, radius),
                         axes=np.vstack([self.axes, np.asarray(axes, dtype=float)]),
                         safety_distance=self.safety_distance, margin=self.margin)

    def mean_contact(self) -> FloatArray:
        """A representative contact distance per target, ``(K,)`` m (used for release)."""
        if not self.ellipse:
            return self.own_radius + self.radii + self.safety_distance
        own = 0.5 * (self.own_axes[0] + self.own_axes[1])
        return own + 0.5 * (self.axes[:, 0] + self.axes[:, 1]) + self.safety_distance

    def contact(self, rel: FloatArray, own_course: FloatArray,
                target_heading: FloatArray, distance: FloatArray | None = None) -> FloatArray:
        """Contact distance for relative positions ``rel`` (target minus own).

        Args:
            rel: ``(B, K, T, 2)``.
            own_course: ``(B, T)`` own heading (course), rad.
            target_heading: ``(K,)`` rad.
            distance: ``np.hypot`` of ``rel``, ``(B, K, T)`` m, when the caller has it.
        Returns:
            ``(B, K, T)`` m (for circles broadcastable ``(1, K, 1)``).
        """
        grow = 0.0 if self.margin is None else np.asarray(self.margin)[None, None, :]
        if not self.ellipse:
            return (self.own_radius + self.radii + self.safety_distance)[None, :, None] + grow
        raw = np.hypot(rel[..., 0], rel[..., 1]) if distance is None else distance
        dist = np.maximum(raw, 1e-9)
        # coincident centres: any direction will do (along north)
        cn = np.where(raw > 1e-9, rel[..., 0] / dist, 1.0)
        ce = np.where(raw > 1e-9, rel[..., 1] / dist, 0.0)
        co, so = np.cos(own_course)[:, None, :], np.sin(own_course)[:, None, :]
        own = _radius(cn * co + ce * so, ce * co - cn * so, *self.own_axes)
        ct, st = np.cos(target_heading)[None, :, None], np.sin(target_heading)[None, :, None]
        a = self.axes[:, 0][None, :, None]
        b = self.axes[:, 1][None, :, None]
        tgt = _radius(cn * ct + ce * st, ce * ct - cn * st, a, b)
        return np.asarray(own + tgt + self.safety_distance + grow, dtype=float)


def _radius(cos_t: FloatArray, sin_t: FloatArray, a: float | FloatArray,
            b: float | FloatArray) -> FloatArray:
    """Radius of an ellipse (semi-axes a along, b across) in direction theta."""
    return np.asarray(a * b / np.sqrt((b * cos_t) ** 2 + (a * sin_t) ** 2), dtype=float)
