"""Seeded grid processes of the environment generators.

A :class:`GridProcess` is simulated on a fixed grid ``t_k = k dt`` from a seeded
numpy ``Generator`` and linearly interpolated in between. The grid is extended in
blocks of a fixed size, so every grid value is the same whatever times a caller asks
for and in whatever order or chunks: a sample depends only on the seed and the time.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError


def generator(seed: int, salt: int) -> np.random.Generator:
    """A Generator for ``seed``, made distinct per generator kind by ``salt``.

    The salt keeps, e.g., the wind gusts and the current variation of one scenario
    statistically independent when both are given the same seed.
    """
    return np.random.default_rng(np.random.SeedSequence([seed, salt]))


class GridProcess(ABC):
    """A seeded discrete-time process on the grid ``t_k = k dt``, linearly interpolated.

    Subclasses give the initial grid value (:meth:`_start`) and advance a block of
    steps from standard-normal noise (:meth:`_advance`).
    """

    block = 1024  # grid steps drawn at a time (fixed: the draws never depend on callers)

    def __init__(self, dt: float, seed: int, salt: int, n_outputs: int, n_noise: int) -> None:
        self.dt = dt
        self._n_noise = n_noise
        self._rng = generator(seed, salt)
        first = self._start(self._rng)
        self._values = np.empty((self.block + 1, n_outputs))
        self._values[0] = first
        self._count = 1

    @abstractmethod
    def _start(self, rng: np.random.Generator) -> FloatArray:
        """Set the internal state; return the output at ``t = 0``."""

    @abstractmethod
    def _advance(self, noise: FloatArray) -> FloatArray:
        """Advance ``len(noise)`` steps with the rows of ``noise``; return the outputs."""

    def _extend_to(self, index: int) -> None:
        while self._count <= index:
            new = self._advance(self._rng.standard_normal((self.block, self._n_noise)))
            if self._count + self.block > self._values.shape[0]:
                grown = np.empty((2 * self._values.shape[0] + self.block, self._values.shape[1]))
                grown[: self._count] = self._values[: self._count]
                self._values = grown
            self._values[self._count : self._count + self.block] = new
            self._count += self.block

    def at(self, t: FloatArray) -> FloatArray:
        """Outputs at the (checked, 1-D) times ``t``: shape ``(n_outputs, len(t))``."""
        if t.size == 0:
            return np.empty((self._values.shape[1], 0))
        position = t / self.dt
        k = np.floor(position).astype(np.int64)
        frac = (position - k)[:, None]
        self._extend_to(int(k.max()) + 1)
        out = (1.0 - frac) * self._values[k] + frac * self._values[k + 1]
        return np.ascontiguousarray(out.T)


class GaussMarkov(GridProcess):
    """Independent first-order Gauss-Markov channels, each kept within bounds.

    Channel ``i`` follows ``x_dot = -(x - mean)/T + sqrt(2/T) std w`` (unit-intensity white
    noise ``w``; stationary standard deviation ``std``), discretised exactly:
    ``x_{k+1} = mean + a (x_k - mean) + std sqrt(1 - a^2) z_k`` with ``a = exp(-dt/T)``,
    then limited to ``[lower, upper]`` (the limiter on the integrator of Fossen 2011,
    sec. 8.3). Starts at ``mean``.
    """

    def __init__(self, mean: FloatArray, std: FloatArray, time_constant: FloatArray,
                 lower: FloatArray, upper: FloatArray, dt: float, seed: int, salt: int) -> None:
        self.mean = mean
        self.lower = lower
        self.upper = upper
        self._decay = np.exp(-dt / time_constant)
        self._scale = std * np.sqrt(1.0 - self._decay**2)
        super().__init__(dt, seed, salt, n_outputs=mean.size, n_noise=mean.size)

    def _start(self, rng: np.random.Generator) -> FloatArray:
        self._x = np.clip(self.mean, self.lower, self.upper)
        return self._x.copy()

    def _advance(self, noise: FloatArray) -> FloatArray:
        out = np.empty_like(noise)
        x = self._x
        increments = noise * self._scale
        for k in range(noise.shape[0]):
            x = np.clip(self.mean + self._decay * (x - self.mean) + increments[k],
                        self.lower, self.upper)
            out[k] = x
        self._x = x
        return out


def varying_part(where: str, *, mean: ArrayLike, std: ArrayLike, time_constant: ArrayLike,
                 lower: ArrayLike, upper: ArrayLike, dt: float, seed: int,
                 salt: int) -> GaussMarkov | None:
    """The seeded Gauss-Markov part of an environment signal, one channel per entry
    (the arguments of :class:`GaussMarkov`, already checked); None when no channel
    varies (every ``std`` is 0). ConfigError naming ``where.dt`` when the grid step
    exceeds the shortest time constant of a varying channel."""
    stds = np.asarray(std, dtype=float)
    constants = np.asarray(time_constant, dtype=float)
    if not np.any(stds > 0.0):
        return None
    shortest = float(np.min(constants[stds > 0.0]))
    if dt > shortest:
        raise ConfigError(f"{where}.dt", f"must be <= the shortest time constant of a varying "
                          f"channel ({shortest:g} s), got {dt!r}")
    return GaussMarkov(mean=np.asarray(mean, dtype=float), std=stds, time_constant=constants,
                       lower=np.asarray(lower, dtype=float), upper=np.asarray(upper, dtype=float),
                       dt=dt, seed=seed, salt=salt)
