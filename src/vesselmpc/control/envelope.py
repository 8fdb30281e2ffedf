"""The manoeuvring envelope of the ship in the OCP (scenario section ``controller.envelope``).

:class:`Envelope` is both the scenario section (pydantic) and the runtime settings the
OCP is built from: surge-speed bounds, a rate-of-turn bound, input-rate bounds and a
yaw-moment bound that shrinks with speed. Every row is soft with an exact L1 penalty
(like the ship-domain rows), so the QP stays solvable when the measured state is
already outside (after a disturbance, or at the start of a run). docs/theory.md
("The manoeuvring envelope") gives the defaults and why.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, model_validator

from vesselmpc.conventions import FloatArray, InputIndex, StateIndex
from vesselmpc.validation import NonNegative, Positive, Strict


class Envelope(Strict):
    """The manoeuvring envelope (soft rows with an exact L1 penalty).

    ``enabled = false`` gives the source's unconstrained setting (only the actuator
    bounds). ``min_surge_speed`` (m/s) and ``max_surge_ratio`` (times the reference
    surge speed at each stage, never below ``min_surge_speed + 0.5``) bound the surge
    speed; ``max_rate_of_turn_deg_s`` bounds the rate of turn; ``max_surge_force_rate``
    (N/s) and ``max_yaw_moment_rate`` (N·m/s) bound how fast the inputs change (0: no
    input-rate bound); the yaw moment is bounded by ``tau_r_max * (c + (1 - c) u^2 /
    (u^2 + u_h^2))`` with ``c = thruster_fraction`` and ``u_h = rudder_half_speed``
    (m/s): rudder force grows with the square of the flow speed, so there is no
    pivoting at rest. ``penalty`` weights the L1 slack of every row (normalised rows).
    """

    enabled: bool = True
    min_surge_speed: NonNegative = 1.0
    max_surge_ratio: Annotated[float, Field(gt=1.0, le=5.0)] = 1.3
    max_rate_of_turn_deg_s: Positive = 2.0
    max_surge_force_rate: NonNegative = 12e3
    max_yaw_moment_rate: NonNegative = 30e3
    thruster_fraction: Annotated[float, Field(ge=0.0, le=1.0)] = 0.05
    rudder_half_speed: Positive = 1.5
    penalty: Positive = 5e6

    @model_validator(mode="after")
    def _rates_together(self) -> Envelope:
        if (self.max_surge_force_rate == 0) != (self.max_yaw_moment_rate == 0):
            raise ValueError("give both max_surge_force_rate and max_yaw_moment_rate, or "
                             "set both to 0 (no input-rate bound)")
        return self

    @property
    def input_rates(self) -> bool:
        """True when the OCP bounds the input rates (its state then carries the input)."""
        return self.enabled and self.max_surge_force_rate > 0

    @property
    def max_rate_of_turn(self) -> float:
        """rad/s."""
        return math.radians(self.max_rate_of_turn_deg_s)

    def max_surge_speed(self, reference_surge: float) -> float:
        """m/s: the upper surge bound for a reference surge speed (m/s)."""
        return max(self.max_surge_ratio * reference_surge, self.min_surge_speed + 0.5)

    def yaw_authority(self, surge: float) -> float:
        """Fraction of ``tau_r_max`` available at surge speed ``surge`` (m/s)."""
        s = surge**2
        c = self.thruster_fraction
        return c + (1 - c) * s / (s + self.rudder_half_speed**2)

    def violation(self, x: FloatArray, tau: FloatArray, tau_prev: FloatArray | None,
                  reference_surge: float, tau_r_bounds: tuple[float, float],
                  sample_time: float) -> float:
        """Largest relative violation of the envelope by a measured state and input (0:
        inside). Each term is normalised by its bound (speed by ``min_surge_speed`` or
        the upper bound, rate of turn by its bound, ...)."""
        u, r = float(x[StateIndex.U]), float(x[StateIndex.R])
        terms = [(self.min_surge_speed - u) / max(self.min_surge_speed, 0.1),
                 u / self.max_surge_speed(reference_surge) - 1.0,
                 abs(r) / self.max_rate_of_turn - 1.0]
        tau_r = float(tau[InputIndex.TAU_R])
        lo, hi = tau_r_bounds
        authority = self.yaw_authority(u)
        terms.append(tau_r / (hi * authority) - 1.0 if tau_r > 0
                     else tau_r / (lo * authority) - 1.0)
        if tau_prev is not None and self.max_surge_force_rate > 0:
            rate = np.abs(np.asarray(tau, dtype=float) - tau_prev) / sample_time
            terms.append(rate[InputIndex.TAU_U] / self.max_surge_force_rate - 1.0)
            terms.append(rate[InputIndex.TAU_R] / self.max_yaw_moment_rate - 1.0)
        return max(0.0, *terms)


SOURCE = Envelope(enabled=False)
"""The source's setting: no envelope beyond the actuator bounds."""
