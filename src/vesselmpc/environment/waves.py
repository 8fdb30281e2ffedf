"""Wave-induced forces (3.30)-(3.37): first-order wave-frequency (WF) part plus drift.

Per degree of freedom i (surge, sway, yaw) the WF force is white noise through

    h_i(s) = k_i s / (s^2 + 2 lambda_i w0_i s + w0_i^2),   k_i = 2 lambda_i w0_i sigma_i
                                                                       (3.31), (3.32)

in the state-space form (3.33)-(3.36), ``x_w = [x_w1, x_w2]`` (3 + 3 states),
``x_w1_dot = x_w2``, ``y_w = x_w2``:

    A_w = [[0, I], [-diag(w0^2), -diag(2 lambda w0)]],  E_w = [[0], [diag(k)]],
    c_w^T = [0, I].

Note: the source prints ``A_w22 = -diag(2 lambda_i w0_i sigma_i)`` under (3.35). That
does not realise (3.31): from ``y = s x_1`` and ``x_1 (s^2 + 2 lambda w0 s + w0^2) = k w``
the damping entry is ``-2 lambda_i w0_i``; sigma enters only through the gain
``k_i`` in ``E_w``. The matrices here are derived from the transfer function (3.31).

Meaning of sigma: with unit-intensity white noise, ``E[w(t) w(s)^T] = I delta(t - s)``,
``sigma_i = |h_i(j w0_i)|`` is the peak gain of the filter, and the stationary output
variance is ``(1/2pi) int |h_i(jw)|^2 dw = k_i^2 / (4 lambda_i w0_i) = lambda_i w0_i
sigma_i^2``, i.e. the WF force has standard deviation

    std_i = sigma_i sqrt(lambda_i w0_i)     (N, N, N·m; sigma_i in N·s^(1/2)).

The total wave force (3.37) is ``tau_wave = y_w + d`` in the body frame, with ``d`` the
slowly varying second-order drift (any :class:`BiasModel`, e.g. a
:class:`RandomWalkBias`, read as a body-frame force; omitted: zero). A mean
drift is often better put into the earth-frame bias ``b`` instead.

Simulation: exact zero-order-hold discretisation on a fixed step ``dt``,
``Phi = expm(A_w dt)`` and the noise covariance ``Q_d = int_0^dt expm(A_w s) E_w E_w^T
expm(A_w^T s) ds`` by Van Loan's method (Van Loan 1978, IEEE TAC 23(3):395-404), so the
grid values have exactly the statistics of the continuous model; linear
interpolation in between.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import cholesky, expm, solve_continuous_lyapunov

from vesselmpc.conventions import FloatArray
from vesselmpc.environment._checks import per_dof, positive, seed_value, times
from vesselmpc.environment._process import GridProcess
from vesselmpc.environment.bias import BiasModel
from vesselmpc.errors import ConfigError

_SALT = 3

DEFAULT_OMEGA0 = 0.8
"""Peak (modal) frequency w0, rad/s: a 7.9 s peak period, a moderate sea for a 32 m ship."""

DEFAULT_DAMPING = 0.1
"""Relative damping lambda: a narrow-banded sea; broader seas need a larger value."""

DEFAULT_STD = (10.0e3, 20.0e3, 100.0e3)
"""Default WF standard deviations (surge N, sway N, yaw N·m), chosen here (the source
gives none). For the 32 m vessel of appendix A they give WF motions of about
std / (m_ii w0^2): 0.13 m surge, 0.18 m sway, 2.5e-3 rad yaw, a moderate sea."""

DEFAULT_SIGMA = tuple(float(s / np.sqrt(DEFAULT_DAMPING * DEFAULT_OMEGA0)) for s in DEFAULT_STD)
"""The source's sigma_i (3.32) for :data:`DEFAULT_STD`: ``std_i / sqrt(lambda w0)``."""

MAX_OMEGA_DT = 0.25
"""Largest ``w0 dt`` allowed (at least 25 grid points per period). Grid values are exact;
midway between grid points the linear interpolation keeps the fraction ``(1 + rho)/2``
of the variance, with ``rho ~ 1 - 2 lambda w0 dt - (w0 dt)^2 / 2`` the one-step
correlation: for lambda = 0.1 about 1 % is lost at the default ``dt = 0.1 s`` and
4 % at the limit. What is lost is the broadband tail of the spectrum, which the ship's
dynamics filter out anyway; sampling at multiples of ``dt`` loses nothing."""


def _psd_factor(scale: FloatArray, unit_matrix: FloatArray) -> FloatArray:
    """``diag(scale) chol(unit_matrix)``: a factor ``L`` of ``diag(s) M diag(s) = L L^T``."""
    return np.asarray(scale[:, None] * cholesky(unit_matrix, lower=True), dtype=float)


class WaveForces:
    """First-order wave forces (3.31)-(3.36) plus drift (3.37), body frame.

    Args:
        sigma: wave intensity sigma_i of (3.32), N·s^(1/2) (yaw: N·m·s^(1/2)), one value
            or one per DOF; the output std is ``sigma sqrt(damping omega0)``.
        omega0: peak frequencies w0_i, rad/s.
        damping: relative damping lambda_i (> 0).
        drift: slowly varying drift d (3.37) as a body-frame force, or None (zero).
        dt: internal time step, s (``omega0 * dt <= 0.25``; best a divisor of the plant's
            step, so that no value is interpolated).
        seed: seed of the white noise (same seed, same realisation).
        stationary_start: draw the initial filter state from the stationary
            distribution (otherwise start at rest, with a transient of ~1/(lambda w0)).
    """

    def __init__(self, sigma: ArrayLike = DEFAULT_SIGMA, omega0: ArrayLike = DEFAULT_OMEGA0,
                 damping: ArrayLike = DEFAULT_DAMPING, *, drift: BiasModel | None = None,
                 dt: float = 0.1, seed: int = 0, stationary_start: bool = True) -> None:
        self.sigma = per_dof("waves.sigma", sigma, "N·s^(1/2)", strictly_positive=False)
        self.omega0 = per_dof("waves.omega0", omega0, "rad/s", strictly_positive=True)
        self.damping = per_dof("waves.damping", damping, "(dimensionless)",
                               strictly_positive=True)
        if drift is not None and not isinstance(drift, BiasModel):
            raise ConfigError("waves.drift", f"expected a BiasModel or None, got {drift!r}")
        self.drift = drift
        self.dt = positive("waves.dt", dt, "s")
        # (relative slack so that dt = MAX_OMEGA_DT / omega0 itself passes despite rounding)
        if self.dt * float(self.omega0.max()) > MAX_OMEGA_DT * (1.0 + 1e-9):
            raise ConfigError("waves.dt", f"must be <= {MAX_OMEGA_DT} / max(omega0) = "
                              f"{MAX_OMEGA_DT / self.omega0.max():.4g} s, got {dt!r}")
        self.seed = seed_value("waves.seed", seed)
        self.stationary_start = bool(stationary_start)
        self._filter = _WaveFilter(self, self.seed)

    @classmethod
    def from_std(cls, std: ArrayLike = DEFAULT_STD, omega0: ArrayLike = DEFAULT_OMEGA0,
                 damping: ArrayLike = DEFAULT_DAMPING, *, drift: BiasModel | None = None,
                 dt: float = 0.1, seed: int = 0, stationary_start: bool = True) -> WaveForces:
        """Waves whose WF force has the stationary standard deviation ``std`` (N, N, N·m)."""
        std_ = per_dof("waves.std", std, "N (yaw N·m)", strictly_positive=False)
        w0 = per_dof("waves.omega0", omega0, "rad/s", strictly_positive=True)
        lam = per_dof("waves.damping", damping, "(dimensionless)", strictly_positive=True)
        return cls(std_ / np.sqrt(lam * w0), w0, lam, drift=drift, dt=dt, seed=seed,
                   stationary_start=stationary_start)

    @property
    def gain(self) -> FloatArray:
        """k_i = 2 lambda_i w0_i sigma_i (3.32)."""
        return 2.0 * self.damping * self.omega0 * self.sigma

    @property
    def output_std(self) -> FloatArray:
        """Stationary standard deviation of the WF force, ``sigma sqrt(lambda w0)`` (N, N, N·m)."""
        return np.asarray(self.sigma * np.sqrt(self.damping * self.omega0), dtype=float)

    @property
    def A(self) -> FloatArray:
        """A_w of (3.35), 6x6, with ``A_w22 = -diag(2 lambda w0)`` (see module note)."""
        a = np.zeros((6, 6))
        a[:3, 3:] = np.eye(3)
        a[3:, :3] = -np.diag(self.omega0**2)
        a[3:, 3:] = -np.diag(2.0 * self.damping * self.omega0)
        return a

    @property
    def E(self) -> FloatArray:
        """E_w of (3.35), 6x3: ``[0; diag(k)]``."""
        e = np.zeros((6, 3))
        e[3:, :] = np.diag(self.gain)
        return e

    @property
    def C(self) -> FloatArray:
        """c_w^T of (3.36), 3x6: ``[0, I]``."""
        c = np.zeros((3, 6))
        c[:, 3:] = np.eye(3)
        return c

    def stationary_covariance(self) -> FloatArray:
        """P solving ``A P + P A^T + E E^T = 0`` (6x6); ``C P C^T = diag(output_std^2)``."""
        return np.asarray(solve_continuous_lyapunov(self.A, -self.E @ self.E.T), dtype=float)

    def discrete_model(self) -> tuple[FloatArray, FloatArray]:
        """``(Phi, Q_d)`` of the exact discretisation on the internal step ``dt``."""
        return _van_loan(self.A, self.E @ self.E.T, self.dt)

    def first_order(self, t: ArrayLike) -> FloatArray:
        """WF force y_w (3.34) at times ``t`` (s): ``(3, n)`` in N, N, N·m."""
        return self._filter.at(times(t))

    def sample(self, t: ArrayLike) -> FloatArray:
        """Wave force ``tau_wave = y_w + d`` (3.37) at times ``t`` (s): ``(3, n)``, body frame."""
        ts = times(t)
        out = self._filter.at(ts)
        if self.drift is not None:
            out = out + self.drift.sample(ts)
        return out

    def describe(self) -> str:
        """One line in SI units."""
        std = ", ".join(f"{s:.4g}" for s in self.output_std)
        text = (f"waves: WF force std [{std}] (N, N, N·m), w0 {self.omega0.tolist()} rad/s, "
                f"lambda {self.damping.tolist()}, seed {self.seed}")
        if self.drift is not None:
            text += f", drift {type(self.drift).__name__}"
        return text


def _van_loan(a: FloatArray, q: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """``Phi = expm(a dt)`` and ``Q_d = int_0^dt expm(a s) q expm(a^T s) ds`` (Van Loan 1978):
    ``expm([[-a, q], [0, a^T]] dt) = [[., G12], [0, G22]]``, ``Phi = G22^T``, ``Q_d = Phi G12``."""
    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -a
    m[:n, n:] = q
    m[n:, n:] = a.T
    g = expm(m * dt)
    phi = g[n:, n:].T
    q_d = phi @ g[:n, n:]
    return np.asarray(phi, dtype=float), np.asarray(0.5 * (q_d + q_d.T), dtype=float)


class _WaveFilter(GridProcess):
    """The three decoupled second-order filters on the fixed grid."""

    def __init__(self, waves: WaveForces, seed: int) -> None:
        a = waves.A
        # The DOFs are decoupled and the gain k_i only scales DOF i, so the covariances
        # are D Q_unit D with D = diag(k, k) and Q_unit those of k = 1: Cholesky factors
        # of the (positive definite) unit matrices stay valid when some sigma_i = 0.
        e_unit = np.zeros((6, 3))
        e_unit[3:, :] = np.eye(3)
        scale = np.concatenate([waves.gain, waves.gain])
        self._phi, q_unit = _van_loan(a, e_unit @ e_unit.T, waves.dt)
        self._noise_factor = _psd_factor(scale, q_unit)
        p_unit = solve_continuous_lyapunov(a, -e_unit @ e_unit.T)
        self._start_factor = _psd_factor(scale, 0.5 * (p_unit + p_unit.T))
        self._stationary = waves.stationary_start
        super().__init__(waves.dt, seed, _SALT, n_outputs=3, n_noise=6)

    def _start(self, rng: np.random.Generator) -> FloatArray:
        z = rng.standard_normal(6)
        self._x = self._start_factor @ z if self._stationary else np.zeros(6)
        return self._x[3:].copy()

    def _advance(self, noise: FloatArray) -> FloatArray:
        increments = noise @ self._noise_factor.T
        out = np.empty((noise.shape[0], 3))
        x, phi = self._x, self._phi
        for k in range(noise.shape[0]):
            x = phi @ x + increments[k]
            out[k] = x[3:]
        self._x = x
        return out
