"""What every solver backend shares: shape checks, warm start, shifting, status, slacks.

A concrete backend implements only the solver call (:meth:`BackendBase._solve`) and
loading an iterate (:meth:`BackendBase._load_iterate`); the base class checks every
array handed in or out with messages naming the expected and actual dimensions (in the
manner of acados' own dimension checks), keeps the last good plan for warm starts and
for shifting, decides ``success`` from the solver status and the finiteness of the
solution, and extracts the largest hard-constraint slack. The result object carries
``success`` and ``message`` (as SciPy's ``solve_ivp`` result does).

With input-rate bounds the solver's state carries the previous input (see
:mod:`vesselmpc.control.problem`): the base class augments the measured state with the
``U_PREV`` stage parameter, and the plans it hands in and out have the ship's six
states only (the extra columns follow from ``U``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.problem import SymbolicOcp
from vesselmpc.control.result import SolveResult
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import DimensionError


def check_array(name: str, value: ArrayLike, shape: tuple[int, ...]) -> FloatArray:
    """``value`` as a float array of exactly ``shape``; DimensionError naming both."""
    if isinstance(value, np.ndarray) and value.dtype == np.float64 and value.shape == shape:
        return value  # the hot path: no conversion
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(name, f"expected a numeric array of shape {shape}: {exc}") from None
    if arr.shape != shape:
        raise DimensionError(name, f"expected shape {shape}, got {arr.shape}")
    return arr


def result_shape_problem(result: SolveResult, steps: int, n_states: int,
                         n_inputs: int) -> str | None:
    """Why ``result`` does not have the problem's dimensions, or None when it does."""
    expected = (("u0", (n_inputs,)), ("X", (steps + 1, n_states)), ("U", (steps, n_inputs)))
    for name, shape in expected:
        got = np.shape(getattr(result, name))
        if got != shape:
            return f"solver output {name}: expected shape {shape}, got {got}"
    return None


def shifted(X: FloatArray, U: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The plan moved one interval forward, the last node and input repeated."""
    return np.vstack([X[1:], X[-1:]]), np.vstack([U[1:], U[-1:]])


class BackendBase(ABC):
    """Base class of the solver backends (see the module docstring).

    Subclasses set :attr:`name` and implement :meth:`_solve`, :meth:`_load_iterate`
    and :meth:`_forget`.

    Attributes:
        rescue_options: options that turn this backend into the converging rescue
            solver of :class:`~vesselmpc.control.controller.NMPCController`, or None
            when the backend already converges every solve (no rescue needed).
    """

    name: ClassVar[str]
    rescue_options: ClassVar[dict[str, Any] | None] = None

    def __init__(self, description: OcpDescription) -> None:
        self.description = description.validate()
        self.symbolic = SymbolicOcp(self.description)
        self.steps = self.description.horizon.steps
        self.n_states = self.description.n_states
        self.nx = self.description.n_solver_states  # the solver's (augmented) states
        self.n_inputs = self.description.n_inputs
        self.n_params = self.symbolic.layout.size
        self.n_path = self.symbolic.path.size
        self.n_terminal = self.symbolic.terminal.size
        self.scale = self.description.scaling.vector
        # slacks are ordered stage by stage (N x n_path), then the terminal rows
        self.hard_rows = np.concatenate([np.tile(self.symbolic.path.hard_mask(), self.steps),
                                         self.symbolic.terminal.hard_mask()]).astype(bool)
        self._has_hard_rows = bool(self.hard_rows.any())
        self._last_good: tuple[FloatArray, FloatArray] | None = None  # X, scaled U
        self._has_iterate = False  # the solver holds a usable iterate (shift it next)
        self._u_prev = np.zeros(self.n_inputs)  # scaled; the last U_PREV seen

    # -- the interface -----------------------------------------------------------------
    def solve(self, x0: ArrayLike, stage_params: ArrayLike) -> SolveResult:
        """Solve from the measured state ``x0`` (6,) with ``stage_params`` (N+1, n_p).

        Warm-starts from the previous solution shifted by one interval.
        """
        x, p = self._check_inputs(x0, stage_params)
        return self._finish(self._solve(x, p, shift=self._has_iterate))

    def solve_again(self, x0: ArrayLike, stage_params: ArrayLike) -> SolveResult:
        """Another iteration on the same problem from the current iterate (no shift)."""
        x, p = self._check_inputs(x0, stage_params)
        return self._finish(self._solve(x, p, shift=False))

    def warm_start(self, x0: ArrayLike, X: ArrayLike, U: ArrayLike) -> None:
        """Make the plan ``X`` (N+1, 6), ``U`` (N, 2; SI) the start of the next solve."""
        x = check_array("x0", x0, (self.n_states,))
        Xs = check_array("X", X, (self.steps + 1, self.n_states)).copy()
        Us = check_array("U", U, (self.steps, self.n_inputs)) / self.scale
        Xs[0] = x
        self._load_iterate(self._augment_state(x), self._augment(Xs, Us), Us)
        self._has_iterate = True

    def reset(self) -> None:
        """Forget the previous solution (the next solve starts cold, exactly as a new
        backend's: the applied input of a previous run is forgotten too)."""
        self._last_good = None
        self._has_iterate = False
        self._u_prev = np.zeros(self.n_inputs)
        self._forget()

    # -- for subclasses ----------------------------------------------------------------
    @abstractmethod
    def _solve(self, x0: FloatArray, params: FloatArray, shift: bool) -> SolveResult:
        """Run the solver from ``x0`` (``nx`` solver states); ``shift``: a new sample,
        move the previous iterate forward."""

    @abstractmethod
    def _load_iterate(self, x0: FloatArray, X: FloatArray, U_scaled: FloatArray) -> None:
        """Make ``X`` (N+1, nx), ``U_scaled`` (checked, ``X[0] = x0``) the solver's iterate."""

    @abstractmethod
    def _forget(self) -> None:
        """Drop solver-side memory on :meth:`reset`."""

    @property
    def last_good(self) -> tuple[FloatArray, FloatArray] | None:
        """``(X, U_scaled)`` of the last successful solve, or None."""
        return self._last_good

    def initial_guess(self, x0: FloatArray, shift: bool) -> tuple[FloatArray, FloatArray]:
        """The last good plan (shifted when ``shift``) or the state held with zero input,
        in solver states (``x0`` has ``nx`` entries)."""
        if self._last_good is None:
            U = np.zeros((self.steps, self.n_inputs))
            X = self._augment(np.tile(x0[:self.n_states], (self.steps + 1, 1)), U)
            X[0] = x0
            return X, U
        X, U = self._last_good
        if shift:
            X, U = shifted(X, U)
        X = self._augment(X.copy(), U)
        X[0] = x0
        return X, U.copy()

    def _augment(self, X: FloatArray, U_scaled: FloatArray) -> FloatArray:
        """Ship states (N+1, 6) -> solver states: the input of the previous stage added."""
        if self.nx == self.n_states:
            return X
        previous = np.vstack([self._u_prev[None, :], U_scaled])
        return np.hstack([X, previous])

    def _augment_state(self, x: FloatArray) -> FloatArray:
        return x if self.nx == self.n_states else np.concatenate([x, self._u_prev])

    def make_result(self, X: ArrayLike, U_scaled: ArrayLike, *, solver_ok: bool, status: int,
                    message: str, iterations: int, solve_time: float,
                    slacks: ArrayLike | None = None, cost: float = float("nan"),
                    finite: bool | None = None) -> SolveResult:
        """A :class:`SolveResult` from raw solver output, with the status logic in one place.

        ``success`` requires the solver's own success, the expected shapes and a finite
        plan. ``slacks`` are the lower slacks of the soft rows (N x n_path, then n_terminal);
        ``constraint_slack`` is the largest one over the hard rows. ``finite``: whether
        ``X`` and ``U`` are finite, when the caller knows it cheaper (one contiguous
        buffer); computed here otherwise.
        """
        Xa, Ua = np.asarray(X, dtype=float), np.asarray(U_scaled, dtype=float)
        problem = None
        if Xa.shape != (self.steps + 1, self.nx):
            problem = (f"solver output X: expected shape {(self.steps + 1, self.nx)}, "
                       f"got {Xa.shape}")
        elif Ua.shape != (self.steps, self.n_inputs):
            problem = (f"solver output U: expected shape {(self.steps, self.n_inputs)}, "
                       f"got {Ua.shape}")
        if problem is not None:
            nan = float("nan")
            return SolveResult(u0=np.full(self.n_inputs, nan),
                               X=np.full((self.steps + 1, self.n_states), nan),
                               U=np.full((self.steps, self.n_inputs), nan), success=False,
                               status=status, message=problem, iterations=iterations,
                               solve_time=solve_time, cost=cost,
                               constraint_slack=float("inf"))
        U_si = Ua * self.scale
        slack = self.hard_slack(slacks)
        result = SolveResult(u0=U_si[0].copy(), X=Xa[:, :self.n_states].copy(), U=U_si,
                             success=solver_ok,
                             status=status, message=message, iterations=iterations,
                             solve_time=solve_time, cost=cost, constraint_slack=slack)
        if finite is None:
            finite = bool(np.isfinite(Xa).all() and np.isfinite(Ua).all())
        if not finite:
            result.success = False
            result.message = f"non-finite solution ({message})"
        return result

    def hard_slack(self, slacks: ArrayLike | None) -> float:
        """Largest slack of a hard constraint row (0 without hard rows)."""
        if not self._has_hard_rows:
            return 0.0
        size = self.hard_rows.size
        s = check_array("solver output slacks", np.zeros(size) if slacks is None else slacks,
                        (size,))
        hard = s[self.hard_rows]
        value = float(hard.max())
        return value if np.isfinite(value) else float("inf")

    # -- internals ---------------------------------------------------------------------
    def _check_inputs(self, x0: ArrayLike, stage_params: ArrayLike) -> tuple[FloatArray,
                                                                               FloatArray]:
        x = check_array("x0", x0, (self.n_states,))
        p = check_array("stage_params", stage_params, (self.steps + 1, self.n_params))
        if self.nx != self.n_states:
            self._u_prev = p[0, self.symbolic.layout.U_PREV].copy()
        return self._augment_state(x), p

    def _finish(self, result: SolveResult) -> SolveResult:
        self._has_iterate = result.success
        self._last_good = (result.X, result.U / self.scale) if result.success else None
        return result
