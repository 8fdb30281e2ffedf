"""Robust constraint tightening: target domains inflated by the prediction uncertainty.

A target is predicted with the constant-velocity model (7.1) (in planned mode a turn
the reports show on the planner's bounded arc: :mod:`vesselmpc.planning.slots`) from a
report that has errors (position, speed, course) and may stop being true (the target
turns or changes speed without telling). The position error of the prediction ``t`` seconds
ahead grows, for independent errors, as

    sigma(t) = sqrt(sigma_0^2 + (sigma_v t)^2 + (a_m t^2 / 2)^2)

with ``sigma_0`` the position error of the report (m), ``sigma_v`` the velocity error
(m/s, speed and course errors together: ``sigma_v^2 = sigma_speed^2 + (V sigma_course)^2``)
and ``a_m`` the acceleration of an unannounced manoeuvre (m/s²): a target turning at
rate ``r`` at speed ``V`` accelerates by ``V r`` sideways. The domain used at stage
``k`` is the target's domain grown by ``min(confidence sigma(t_k), max_margin)``:
the constraint is tightened more the further ahead it is. This follows the
chance-constrained collision avoidance of Zhu and Alonso-Mora (2019, "Chance-Constrained
Collision Avoidance for MAVs in Dynamic Environments", IEEE RA-L 4(2)): the obstacle's
position covariance is propagated along the horizon and the separation constraint is
tightened by a multiple of its standard deviation (here isotropic, so the tightening
is a domain inflation and the OCP keeps its structure). Johansen, Perez and
Cristofaro (2016, "Ship Collision Avoidance and COLREGS Compliance using
Simulation-Based Control Behavior Selection with Predictive Hazard Assessment", IEEE
T-ITS) handle the same uncertainty by evaluating several obstacle scenarios; one
inflated domain per stage is the cheaper bound that fits an NMPC's fixed parameters.
The cap keeps the far stages, which are re-planned many
times before they matter, from dominating the plan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesselmpc.conventions import FloatArray
from vesselmpc.validation import NonNegative, Section


@dataclass(frozen=True)
class RobustMargin(Section, path="collision.robust"):
    """Per-stage growth of a target's domain, m: ``min(confidence sigma(t), max_margin)``
    with ``sigma(t) = sqrt(position_std^2 + (velocity_std t)^2 + (manoeuvre_acceleration
    t^2/2)^2)`` (see the module docstring and docs/theory.md section 6).

    Attributes:
        enabled: False: no tightening (the nominal domains).
        position_std: sigma_0, m.
        velocity_std: sigma_v, m/s.
        manoeuvre_acceleration: a_m, m/s².
        confidence: the multiple of sigma added to the domain.
        max_margin: cap of the added margin, m.

    Also the scenario section ``[collision.robust]``: defaults and bounds are these.
    """

    enabled: bool = True
    position_std: NonNegative = 5.0
    velocity_std: NonNegative = 0.3
    manoeuvre_acceleration: NonNegative = 0.03
    confidence: NonNegative = 2.0
    max_margin: NonNegative = 60.0

    def sigma(self, dt: FloatArray) -> FloatArray:
        """1-sigma position error of the CV prediction ``dt`` s ahead (m)."""
        t = np.maximum(np.asarray(dt, dtype=float), 0.0)
        return np.sqrt(self.position_std ** 2 + (self.velocity_std * t) ** 2
                       + (0.5 * self.manoeuvre_acceleration * t ** 2) ** 2)

    def margin(self, dt: FloatArray) -> FloatArray:
        """What is added to the target's domain (radius, or each semi-axis) ``dt`` s
        after its report (m); zeros when disabled."""
        t = np.asarray(dt, dtype=float)
        if not self.enabled:
            return np.zeros_like(t)
        return np.minimum(self.confidence * self.sigma(t), self.max_margin)
