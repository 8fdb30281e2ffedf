"""CasADi + IPOPT backend: the same OCP solved to convergence.

The reference for correctness (and the fallback where acados is unavailable):
direct multiple shooting with the same discrete dynamics, residuals, weights and
soft constraints as the acados backend, the stage cost weighted by ``Ts`` as acados
does, solved by IPOPT with the exact Hessian.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np

from vesselmpc.control.backends.base import BackendBase
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.result import SolveResult
from vesselmpc.conventions import FloatArray


class IpoptBackend(BackendBase):
    """IPOPT on the multiple-shooting NLP of one :class:`OcpDescription`.

    Args:
        description: the problem.
        tol: IPOPT convergence tolerance.
        max_iter: IPOPT iteration limit.
        ipopt_options: extra ``ipopt.*`` options.
    """

    name = "ipopt"

    def __init__(self, description: OcpDescription, *, tol: float = 1e-8, max_iter: int = 500,
                 ipopt_options: dict[str, Any] | None = None) -> None:
        super().__init__(description)
        sym = self.symbolic
        n, nx, nu = self.steps, self.nx, self.n_inputs
        n_p, nh, nh_e = sym.layout.size, sym.path.size, sym.terminal.size
        self._dims = (n, nx, nu, n_p, nh, nh_e)
        ts = description.horizon.sample_time
        F = sym.function("dynamics")
        res = sym.function("residual")
        res_e = sym.function("residual_terminal")
        path = sym.function("path")
        term = sym.function("terminal")
        X = ca.SX.sym("X", nx, n + 1)
        U = ca.SX.sym("U", nu, n)
        S = ca.SX.sym("S", nh, n)
        S_e = ca.SX.sym("S_e", nh_e, 1)
        P = ca.SX.sym("P", n_p, n + 1)
        x_init = ca.SX.sym("x_init", nx)
        W, W_e = ca.DM(sym.W), ca.DM(sym.W_terminal)
        lin, quad = (ca.DM(w) for w in sym.slack_weights(sym.path))
        lin_e, quad_e = (ca.DM(w) for w in sym.slack_weights(sym.terminal))
        cost = ca.SX(0)
        g = [X[:, 0] - x_init]
        for k in range(n):
            y = res(X[:, k], U[:, k], P[:, k])
            stage = 0.5 * ca.bilin(W, y, y)
            if nh:
                stage += ca.dot(lin, S[:, k]) + 0.5 * ca.dot(quad, S[:, k] ** 2)
            cost += ts * stage
            g.append(X[:, k + 1] - F(X[:, k], U[:, k], P[:, k]))
            if nh:
                g.append(path(X[:, k], U[:, k], P[:, k]) + S[:, k])
        y_e = res_e(X[:, n], P[:, n])
        cost += 0.5 * ca.bilin(W_e, y_e, y_e)
        if nh_e:
            cost += ca.dot(lin_e, S_e) + 0.5 * ca.dot(quad_e, S_e**2)
            g.append(term(X[:, n], P[:, n]) + S_e)
        variables = ca.vertcat(ca.vec(X), ca.vec(U), ca.vec(S), ca.vec(S_e))
        params = ca.vertcat(x_init, ca.vec(P))
        opts: dict[str, Any] = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
                                "ipopt.tol": tol, "ipopt.max_iter": max_iter,
                                "ipopt.acceptable_tol": 10 * tol}
        opts.update({f"ipopt.{k}": v for k, v in (ipopt_options or {}).items()})
        self._solver = ca.nlpsol("vesselmpc_ipopt", "ipopt",
                                 {"x": variables, "f": cost, "g": ca.vertcat(*g), "p": params},
                                 opts)
        # bounds
        n_x_all, n_u_all = nx * (n + 1), nu * n
        lower = np.concatenate([np.full(n_x_all, -np.inf),
                                np.tile(description.scaled_lower, n),
                                np.zeros(nh * n + nh_e)])
        upper = np.concatenate([np.full(n_x_all, np.inf), np.tile(description.scaled_upper, n),
                                np.full(nh * n + nh_e, np.inf)])
        self._lbx, self._ubx = lower, upper
        lbg, ubg = [np.zeros(nx)], [np.zeros(nx)]
        for _ in range(n):
            lbg.append(np.zeros(nx))
            ubg.append(np.zeros(nx))
            if nh:
                lbg.append(np.zeros(nh))
                ubg.append(np.full(nh, np.inf))
        if nh_e:
            lbg.append(np.zeros(nh_e))
            ubg.append(np.full(nh_e, np.inf))
        self._lbg, self._ubg = np.concatenate(lbg), np.concatenate(ubg)
        self._n_x_all, self._n_u_all = n_x_all, n_u_all
        self._last: SolveResult | None = None
        self._guess: tuple[FloatArray, FloatArray] | None = None

    def _forget(self) -> None:
        self._last = None
        self._guess = None

    def _load_iterate(self, x0: FloatArray, X: FloatArray, U_scaled: FloatArray) -> None:
        self._guess = (X, U_scaled)
        self._last = None

    def _solve(self, x0: FloatArray, params: FloatArray, shift: bool) -> SolveResult:
        if not shift and self._guess is None and self._last is not None and self._last.success:
            # IPOPT solves to convergence: another iteration would change nothing
            return replace(self._last, iterations=0, solve_time=0.0)
        n, _, _, _, nh, nh_e = self._dims
        if self._guess is not None:
            X, U = self._guess
            self._guess = None
        else:
            X, U = self.initial_guess(x0, shift=shift)
        guess = np.concatenate([X.ravel(), U.ravel(), np.zeros(nh * n + nh_e)])
        p = np.concatenate([x0, params.reshape(-1)])  # P is column-major (n_p x N+1)
        start = time.perf_counter()
        sol = self._solver(x0=guess, p=p, lbx=self._lbx, ubx=self._ubx,
                           lbg=self._lbg, ubg=self._ubg)
        elapsed = time.perf_counter() - start
        stats = self._solver.stats()
        w = np.asarray(sol["x"]).reshape(-1)
        n_xu = self._n_x_all + self._n_u_all
        result = self.make_result(
            w[:self._n_x_all].reshape(self.steps + 1, self.nx),
            w[self._n_x_all:n_xu].reshape(self.steps, self.n_inputs),
            solver_ok=bool(stats.get("success", False)),
            status=0 if stats.get("success", False) else 1,
            message=str(stats.get("return_status", "")),
            iterations=int(stats.get("iter_count", 0)), solve_time=elapsed,
            slacks=w[n_xu:], cost=float(sol["f"]))
        self._last = result
        return result
