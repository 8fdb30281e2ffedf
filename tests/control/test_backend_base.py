"""The backend base class: shape checks, status logic, warm start, shift, slacks."""

from __future__ import annotations

import numpy as np
import pytest

from vesselmpc.control.backends import (
    DEFAULT_BACKEND,
    builtin_backends,
    make_backend,
    rescue_options,
)
from vesselmpc.control.backends.base import BackendBase, shifted
from vesselmpc.control.ocp import CollisionSettings, Horizon, OcpDescription
from vesselmpc.control.result import SolveResult
from vesselmpc.errors import DimensionError, SolverError
from vesselmpc.models import get_vessel

SPEC = get_vessel("abdelaal2018")
N = 5
DESC = OcpDescription(vessel=SPEC, limits=SPEC.limits,
                      horizon=Horizon(steps=N, sample_time=5.0, substeps=2),
                      collision=CollisionSettings(max_targets=1))
X0 = np.array([0.0, 0.0, 0.3, 5.0, 0.0, 0.0])


class Scripted(BackendBase):
    """A backend whose 'solver' returns a scripted plan and records its iterates."""

    name = "scripted"

    def __init__(self, description: OcpDescription) -> None:
        super().__init__(description)
        self.ok = True
        self.X = np.arange((N + 1) * 6, dtype=float).reshape(N + 1, 6)
        self.U = np.arange(N * 2, dtype=float).reshape(N, 2)
        self.slacks = np.zeros(self.hard_rows.size)
        self.loaded: list[tuple[np.ndarray, np.ndarray]] = []
        self.shifts: list[bool] = []

    def _solve(self, x0: np.ndarray, params: np.ndarray, shift: bool) -> SolveResult:
        self.shifts.append(shift)
        if not self._has_iterate:
            self._load_iterate(x0, *self.initial_guess(x0, shift=False))
        return self.make_result(self.X, self.U, solver_ok=self.ok, status=0 if self.ok else 4,
                                message="ok" if self.ok else "QP solver failed",
                                iterations=1, solve_time=1e-3, slacks=self.slacks)

    def _load_iterate(self, x0: np.ndarray, X: np.ndarray, U_scaled: np.ndarray) -> None:
        self.loaded.append((X.copy(), U_scaled.copy()))

    def _forget(self) -> None:
        self.loaded.clear()


def params() -> np.ndarray:
    return np.zeros((N + 1, DESC.layout.size))


def test_input_shapes_are_checked_with_both_dimensions_named() -> None:
    b = Scripted(DESC)
    with pytest.raises(DimensionError, match=r"x0: expected shape \(6,\), got \(6, 1\)"):
        b.solve(X0[:, None], params())
    with pytest.raises(DimensionError,
                       match=rf"stage_params: expected shape \({N + 1}, {DESC.layout.size}\), "
                             rf"got \({N}, {DESC.layout.size}\)"):
        b.solve(X0, params()[:-1])
    with pytest.raises(DimensionError, match=rf"U: expected shape \({N}, 2\), got \({N}, 3\)"):
        b.warm_start(X0, np.zeros((N + 1, 6)), np.zeros((N, 3)))


def test_status_logic_and_scaling() -> None:
    b = Scripted(DESC)
    r = b.solve(X0, params())
    assert r.success and r.message == "ok"
    np.testing.assert_allclose(r.U, b.U * DESC.scaling.vector)  # SI out of scaled inputs
    np.testing.assert_allclose(r.u0, r.U[0])
    b.ok = False
    r = b.solve(X0, params())
    assert not r.success and r.status == 4 and r.message == "QP solver failed"
    b.ok = True
    b.X = b.X.copy()
    b.X[2, 3] = np.nan
    r = b.solve(X0, params())
    assert not r.success and r.message.startswith("non-finite solution")
    b.X = np.zeros((N, 6))  # one node short: a wrong-shaped solver output
    r = b.solve(X0, params())
    assert not r.success
    assert r.message == f"solver output X: expected shape ({N + 1}, 6), got ({N}, 6)"
    assert r.X.shape == (N + 1, 6) and r.U.shape == (N, 2)  # logged with the right shapes


def test_shift_after_success_and_cold_start_after_failure() -> None:
    b = Scripted(DESC)
    b.solve(X0, params())
    b.solve(X0, params())
    b.solve_again(X0, params())
    assert b.shifts == [False, True, False]
    b.ok = False
    b.solve(X0, params())
    b.ok = True
    b.loaded.clear()
    b.solve(X0, params())
    assert b.shifts[-1] is False  # a failed solve leaves nothing to shift
    (X, U), = b.loaded  # cold start: the state held, zero input
    np.testing.assert_allclose(X, np.tile(X0, (N + 1, 1)))
    np.testing.assert_allclose(U, 0.0)


def test_warm_start_pins_the_initial_state_and_scales() -> None:
    b = Scripted(DESC)
    X = np.ones((N + 1, 6))
    U = np.full((N, 2), 2e3)
    b.warm_start(X0, X, U)
    (Xl, Ul), = b.loaded
    np.testing.assert_allclose(Xl[0], X0)
    np.testing.assert_allclose(Xl[1:], 1.0)
    np.testing.assert_allclose(Ul, np.tile(2e3 / DESC.scaling.vector, (N, 1)))
    b.solve(X0, params())
    assert b.shifts == [True]  # a warm-started plan is shifted by the next sample


def test_hard_slack_reads_only_hard_rows() -> None:
    b = Scripted(DESC)
    assert b.hard_rows.any() and not b.hard_rows.all()  # domain rows and COLREGs rows
    b.slacks = np.where(b.hard_rows, 0.0, 5.0)  # large slack only on COLREGs rows
    assert b.solve(X0, params()).constraint_slack == 0.0
    b.slacks = np.where(b.hard_rows, 0.25, 5.0)
    assert b.solve(X0, params()).constraint_slack == 0.25
    b.slacks = np.zeros(3)
    with pytest.raises(DimensionError, match="slacks"):
        b.solve(X0, params())


def test_shifted_repeats_the_last_node() -> None:
    X = np.arange(4.0)[:, None] * np.ones((1, 6))
    U = np.arange(3.0)[:, None] * np.ones((1, 2))
    Xs, Us = shifted(X, U)
    np.testing.assert_allclose(Xs[:, 0], [1, 2, 3, 3])
    np.testing.assert_allclose(Us[:, 0], [1, 2, 2])


def test_names_and_rescue_options_come_from_the_registry() -> None:
    assert builtin_backends() == ["acados", "ipopt"]
    assert DEFAULT_BACKEND in builtin_backends()
    assert rescue_options("acados") == {"nlp_solver": "SQP", "max_iter": 30, "tol": 1e-4,
                                        "tol_stat": 1e-2, "chunk_iterations": None}
    assert rescue_options("ipopt") is None  # converges every solve: no rescue


def test_the_qp_tolerance_goes_only_to_a_backend_that_solves_qps() -> None:
    from vesselmpc.control.backends import main_options

    assert main_options("acados", 1e-4) == {"qp_tol": 1e-4}
    assert main_options("ipopt", 1e-4) == {}  # no QP: the setting means nothing there
    assert main_options("acados", None) == {}


def test_schema_rejects_an_unknown_backend_listing_the_registry() -> None:
    from pydantic import ValidationError

    from vesselmpc.scenario.controller import ControllerConfig

    with pytest.raises(ValidationError, match=r"unknown backend 'osqp'.*\['acados', 'ipopt'\]"):
        ControllerConfig(backend="osqp")


@pytest.mark.acados
def test_acados_update_status_is_checked() -> None:
    backend = make_backend("acados", DESC)
    assert backend.solve(X0, params()).success

    def broken(*_args: object) -> int:
        return 1

    backend._update = broken  # the generated C update reports a short buffer
    with pytest.raises(SolverError, match=r"custom update \(set\) returned 1"):
        backend.solve(X0, params())
