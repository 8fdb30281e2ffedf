"""acados backend: multiple shooting, SQP real-time iteration, Gauss-Newton, HPIPM.

The generated solver is cached on disk under a hash of the problem and of the
options (see :mod:`vesselmpc.control.backends.cache`), built under an inter-process
lock, and driven through one custom C update per step
(:mod:`vesselmpc.control.backends.acados_codegen`).
"""

from __future__ import annotations

import contextlib
import ctypes
import hashlib
import io
import json
import math
import os
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from vesselmpc.control.acados_env import acados_template, library_version
from vesselmpc.control.backends import acados_codegen
from vesselmpc.control.backends.base import BackendBase
from vesselmpc.control.backends.cache import build_lock, cache_root
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.problem import ConstraintRows
from vesselmpc.control.result import SolveResult
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError, DimensionError, SolverError, SolverUnavailableError

# Bump when the generated code or the way the OCP is handed to acados changes.
GENERATOR_VERSION = "3"



def solver_name(problem_digest: str, options: dict[str, Any], fingerprint: str,
                acados_version: str) -> str:
    """The generated solver's model name and cache folder name: a hash of the problem
    (its digest and expression fingerprint), the options, the generator version and
    the version of the acados libraries it links against."""
    key = hashlib.sha256(json.dumps(
        [GENERATOR_VERSION, problem_digest, options, fingerprint, acados_version],
        sort_keys=True).encode()).hexdigest()[:16]
    return f"vm_{key}"


_STATUS = {
    0: "success",
    1: "NaN or Inf in the solver",
    2: "maximum number of iterations reached",
    3: "minimum step size reached",
    4: "QP solver failed",
    5: "solver ready (not yet solved)",
}

QP_FAILURE = 4
"""acados' status when the QP solver failed (``ACADOS_QP_FAILURE``; the QP status it
prints, ``QP solver returned error status 3``, is HPIPM's minimum step length or NaN:
acados maps both to 3)."""

_NLP_SOLVERS = ("SQP_RTI", "SQP")
_HPIPM_MODES = ("SPEED", "BALANCE", "ROBUST", "SPEED_ABS")
_QP_SOLVERS = ("PARTIAL_CONDENSING_HPIPM", "FULL_CONDENSING_HPIPM", "FULL_CONDENSING_QPOASES")


class AcadosBackend(BackendBase):
    """acados OCP solver for one :class:`OcpDescription`.

    Args:
        description: the problem.
        nlp_solver: ``"SQP_RTI"`` (one Gauss-Newton QP per step, the real-time
            iteration; default) or ``"SQP"`` (iterate to convergence).
        qp_solver: HPIPM with partial (default) or full condensing, or qpOASES.
        max_iter: SQP iterations when ``nlp_solver="SQP"``.
        tol: SQP tolerance (equalities, inequalities, complementarity) for ``"SQP"``.
        tol_stat: stationarity tolerance for ``"SQP"`` (default ``tol``); absolute, so
            scale it with the cost (the tracking cost is of order 1e6-1e7).
        qp_iter_max: interior-point iterations of the QP solver.
        qp_cond_steps: horizon after partial condensing (default: a third of N, which
            measured fastest for the ship problem at N = 30).
        hpipm_mode: HPIPM's preset, ``"SPEED"`` (default: about 3x faster than
            ``"BALANCE"`` on the collision-avoidance QPs, with the same closed loops in
            every shipped scenario), ``"BALANCE"``, ``"ROBUST"`` or ``"SPEED_ABS"``.
        cache_dir: where generated solvers are kept (default: the vesselmpc cache).
        qp_tol: the QP solver's tolerances (stationarity, equalities, inequalities,
            complementarity), set at run time (None: HPIPM's own for the mode). Looser
            means fewer interior-point iterations per QP: 1e-4 takes the real-time
            iteration's QP with ten targets from 13 to 8 (``controller.qp_tolerance``).
    """

    name = "acados"
    accepts_qp_tolerance: ClassVar[bool] = True
    # a converging SQP with line search for the steps the real-time iteration leaves
    # with a violated domain (see vesselmpc.control.rescue.Rescue); each call makes at most
    # chunk_iterations iterations, continuing from the last, so that the controller
    # can stop at its budget between calls (controller.rescue_chunk_iterations;
    # None: one call of max_iter)
    rescue_options: ClassVar[dict[str, Any] | None] = {
        "nlp_solver": "SQP", "max_iter": 30, "tol": 1e-4, "tol_stat": 1e-2,
        "chunk_iterations": None}

    def __init__(self, description: OcpDescription, *, nlp_solver: str = "SQP_RTI",
                 qp_solver: str = "PARTIAL_CONDENSING_HPIPM", max_iter: int = 200,
                 tol: float = 1e-8, tol_stat: float | None = None, qp_iter_max: int = 100,
                 qp_cond_steps: int | None = None, hpipm_mode: str = "SPEED",
                 cache_dir: str | Path | None = None,
                 chunk_iterations: int | None = None, qp_tol: float | None = None) -> None:
        if nlp_solver not in _NLP_SOLVERS:
            raise ConfigError("backend.nlp_solver", f"must be one of {_NLP_SOLVERS}, "
                              f"got {nlp_solver!r}")
        if hpipm_mode not in _HPIPM_MODES:
            raise ConfigError("backend.hpipm_mode", f"must be one of {_HPIPM_MODES}, "
                              f"got {hpipm_mode!r}")
        if qp_solver not in _QP_SOLVERS:
            raise ConfigError("backend.qp_solver", f"must be one of {_QP_SOLVERS}, "
                              f"got {qp_solver!r}")
        if qp_tol is not None and not (math.isfinite(qp_tol) and qp_tol > 0.0):
            raise ConfigError("backend.qp_tol", f"must be a positive number, got {qp_tol!r}")
        super().__init__(description)
        self.options: dict[str, Any] = {"nlp_solver": nlp_solver, "qp_solver": qp_solver,
                                         "max_iter": int(max_iter), "tol": float(tol),
                                         "tol_stat": float(tol if tol_stat is None else tol_stat),
                                         "qp_iter_max": int(qp_iter_max),
                                         "qp_cond_steps": int(qp_cond_steps or max(
                                             1, -(-description.horizon.steps // 3))),
                                         "hpipm_mode": hpipm_mode}
        self._symbolic = self.symbolic
        self._n = self.steps
        self._nx, self._nu = self.nx, self.n_inputs
        self._np = self.n_params
        self._ns, self._ns_e = self.n_path, self.n_terminal
        self.model_name = solver_name(description.digest(), self.options,
                                      self._symbolic.fingerprint(), library_version())
        root = Path(cache_dir) if cache_dir is not None else cache_root() / "acados"
        self.directory = root / self.model_name
        self._solver = self._load_or_build()
        lib = self._solver.shared_lib
        self._out_set = lib.ocp_nlp_out_set
        self._out_set.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                  ctypes.c_int, ctypes.c_char_p, ctypes.c_void_p]
        dims_get = lib.ocp_nlp_dims_get_from_attr
        dims_get.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                             ctypes.c_int, ctypes.c_char_p]
        dims_get.restype = ctypes.c_int
        solver = self._solver
        # the iterate's stage widths (the same at every stage set by _set_trajectory)
        self._stage_width = {field: int(dims_get(solver.nlp_config, solver.nlp_dims,
                                                 solver.nlp_out, 0, field))
                             for field in (b"x", b"u")}
        if qp_tol is not None:  # a run-time option: the generated code is the same
            for name in ("qp_tol_stat", "qp_tol_eq", "qp_tol_ineq", "qp_tol_comp"):
                self._solver.options_set(name, float(qp_tol))
        self._update = getattr(lib, f"{self.model_name}_acados_custom_update")
        self._update.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_int]
        self._update.restype = ctypes.c_int
        self.chunk_iterations: int | None = None
        if chunk_iterations is not None:
            self._set_iteration_limit(int(chunk_iterations))
        self._solve_c = getattr(lib, f"{self.model_name}_acados_solve")
        self._solve_c.argtypes = [ctypes.c_void_p]
        self._solve_c.restype = ctypes.c_int
        self._capsule = self._solver.capsule
        self._dirty = False  # the last solve failed (NaN, QP failure): reset before reuse
        n, nx, nu, n_p = self._n, self._nx, self._nu, self._np
        self._set_buf = np.zeros(2 + nx + (n + 1) * n_p)
        self._get_buf = np.zeros(1 + (n + 1) * nx + n * nu + 2 + n * self._ns + self._ns_e)
        self._get_buf[0] = acados_codegen.MODE_GET
        self._set_ptr = self._set_buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self._get_ptr = self._get_buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    # -- generation --------------------------------------------------------------------
    def _ocp(self) -> Any:
        at = acados_template()
        sym, desc = self._symbolic, self.description
        model = at.AcadosModel()
        model.name = self.model_name
        model.x, model.u, model.p = sym.x, sym.u, sym.p
        model.disc_dyn_expr = sym.x_next
        model.cost_y_expr = sym.residual
        model.cost_y_expr_e = sym.residual_terminal
        ocp = at.AcadosOcp()
        ocp.model = model
        ocp.dims.N = self._n
        ocp.cost.cost_type = "NONLINEAR_LS"
        ocp.cost.cost_type_e = "NONLINEAR_LS"
        ocp.cost.W = sym.W
        ocp.cost.W_e = sym.W_terminal
        ocp.cost.yref = np.zeros(sym.W.shape[0])
        ocp.cost.yref_e = np.zeros(sym.W_terminal.shape[0])
        ocp.constraints.x0 = np.zeros(self._nx)
        ocp.constraints.lbu = desc.scaled_lower
        ocp.constraints.ubu = desc.scaled_upper
        ocp.constraints.idxbu = np.arange(self._nu)
        self._soft_rows(ocp, sym.path, terminal=False)
        self._soft_rows(ocp, sym.terminal, terminal=True)
        ocp.parameter_values = np.zeros(self._np)
        opts = ocp.solver_options
        opts.tf = desc.horizon.duration
        opts.integrator_type = "DISCRETE"
        opts.nlp_solver_type = self.options["nlp_solver"]
        opts.hessian_approx = "GAUSS_NEWTON"
        opts.qp_solver = self.options["qp_solver"]
        opts.qp_solver_iter_max = self.options["qp_iter_max"]
        if self.options["qp_solver"].startswith("PARTIAL"):
            opts.qp_solver_cond_N = self.options["qp_cond_steps"]
        if "HPIPM" in self.options["qp_solver"]:
            opts.hpipm_mode = self.options["hpipm_mode"]
        opts.nlp_solver_max_iter = self.options["max_iter"]
        if self.options["nlp_solver"] == "SQP":
            # full Gauss-Newton steps can cycle far from the solution: line search
            opts.globalization = "MERIT_BACKTRACKING"
        opts.nlp_solver_tol_stat = self.options["tol_stat"]
        opts.nlp_solver_tol_eq = self.options["tol"]
        opts.nlp_solver_tol_ineq = self.options["tol"]
        opts.nlp_solver_tol_comp = self.options["tol"]
        opts.print_level = 0
        opts.custom_update_filename = "vesselmpc_update.c"
        opts.custom_update_header_filename = "vesselmpc_update.h"
        opts.custom_update_copy = False
        ocp.code_export_directory = str(self.directory / "c_generated_code")
        return ocp

    def _soft_rows(self, ocp: Any, rows: ConstraintRows, terminal: bool) -> None:
        kinds = rows.kinds
        if not kinds:
            return
        expr = rows.stacked()
        upper = np.asarray(rows.upper, dtype=float)
        n = len(kinds)
        linear, quadratic = self._symbolic.slack_weights(rows)
        if terminal:
            ocp.model.con_h_expr_e = expr
            ocp.constraints.lh_e, ocp.constraints.uh_e = np.zeros(n), upper
            ocp.constraints.idxsh_e = np.arange(n)
            ocp.cost.zl_e, ocp.cost.zu_e, ocp.cost.Zl_e, ocp.cost.Zu_e = (
                linear, linear, quadratic, quadratic)
        else:
            ocp.model.con_h_expr = expr
            ocp.constraints.lh, ocp.constraints.uh = np.zeros(n), upper
            ocp.constraints.idxsh = np.arange(n)
            ocp.cost.zl, ocp.cost.zu, ocp.cost.Zl, ocp.cost.Zu = (
                linear, linear, quadratic, quadratic)

    def _load_or_build(self) -> Any:
        at = acados_template()
        ocp = self._ocp()
        json_file = self.directory / "ocp.json"
        code_dir = self.directory / "c_generated_code"
        library = code_dir / f"libacados_ocp_solver_{self.model_name}.so"
        with build_lock(self.directory):
            built = library.is_file() and json_file.is_file()
            if built:
                _use_installed_libraries(json_file, ocp.acados_lib_path)
            else:
                code_dir.mkdir(parents=True, exist_ok=True)
                (code_dir / "vesselmpc_update.h").write_text(acados_codegen.header(self.model_name))
                (code_dir / "vesselmpc_update.c").write_text(acados_codegen.source(
                    self.model_name, self._nx, self._nu, self._np, self._ns, self._ns_e))
            try:
                with contextlib.redirect_stdout(io.StringIO()), _interruptible_system():
                    solver = at.AcadosOcpSolver(ocp, json_file=str(json_file), build=not built,
                                                generate=not built, verbose=False)
            except (OSError, RuntimeError, Exception) as exc:
                raise SolverUnavailableError(
                    f"acados solver generation/build failed in {self.directory}: {exc}") from exc
            if not library.is_file():
                raise SolverUnavailableError(f"acados build produced no library {library}")
        return solver

    def _set_iteration_limit(self, iterations: int) -> None:
        """SQP iterations per call, set in the built solver (not part of the cache key:
        the generated code is the same; acados' ``ocp_nlp_solver_opts_set``)."""
        if not 1 <= iterations <= self.options["max_iter"]:
            raise ConfigError("backend.chunk_iterations", f"must be in 1..max_iter = "
                              f"{self.options['max_iter']}, got {iterations}")
        lib, solver = self._solver.shared_lib, self._solver
        lib.ocp_nlp_solver_opts_set.argtypes = [ctypes.c_void_p, ctypes.c_void_p,
                                                ctypes.c_char_p, ctypes.c_void_p]
        value = ctypes.c_int(iterations)
        lib.ocp_nlp_solver_opts_set(solver.nlp_config, solver.nlp_opts, b"max_iter",
                                    ctypes.byref(value))
        self.chunk_iterations = iterations

    # -- solving -----------------------------------------------------------------------
    def _forget(self) -> None:
        self._solver.reset()
        self._dirty = False

    def _load_iterate(self, x0: FloatArray, X: FloatArray, U_scaled: FloatArray) -> None:
        if self._dirty:
            # after a failed QP the multipliers, slacks and QP memory are suspect: left
            # over (HPIPM NaN, minimum step), they made every later solve from any warm
            # start fail too (the rescue solver, which keeps no last good plan, never
            # recovered); otherwise they are kept (the real-time iteration continues
            # better from its own multipliers)
            self._solver.reset()
            self._dirty = False
        self._set_trajectory(b"x", X, self.steps + 1)
        self._set_trajectory(b"u", U_scaled, self.steps)

    def _set_trajectory(self, field: bytes, rows: FloatArray, stages: int) -> None:
        """Stages ``0..stages-1`` of iterate ``field`` from the rows of ``rows``: acados'
        ``ocp_nlp_out_set`` per stage, the dimension checked once (its Python ``set``
        checks and converts at every stage: 1.5 ms for a warm start at N = 40)."""
        solver = self._solver
        data = np.ascontiguousarray(rows, dtype=np.float64)
        width = self._stage_width[field]
        if data.shape != (stages, width):
            raise DimensionError(f"iterate {field.decode()}",
                                 f"expected ({stages}, {width}), got {data.shape}")
        base, stride = data.ctypes.data, data.strides[0]
        for k in range(stages):
            self._out_set(solver.nlp_config, solver.nlp_dims, solver.nlp_out, k, field,
                          ctypes.c_void_p(base + k * stride))

    def _solve(self, x0: FloatArray, params: FloatArray, shift: bool) -> SolveResult:
        buf = self._set_buf
        buf[0] = acados_codegen.MODE_SET
        buf[1] = 1.0 if shift else 0.0
        buf[2:2 + self.nx] = x0
        buf[2 + self.nx:] = params.ravel()
        if not self._has_iterate:
            self._load_iterate(x0, *self.initial_guess(x0, shift=False))
        result = self._run()
        # an SQP chunk that ran out of iterations (status 2) is continued by the next
        # call from where it stopped, not restarted (see vesselmpc.control.rescue.Rescue)
        chunk_end = self.chunk_iterations is not None and result.status == 2 and result.finite
        if not result.success and not chunk_end and self.last_good is not None:
            # An occasional RTI QP fails numerically (HPIPM NaN); one retry from the
            # last good plan (shifted when this is a new sample) with fresh QP memory
            # usually recovers.
            self._solver.reset()
            self._load_iterate(x0, *self.initial_guess(x0, shift=shift))
            buf[1] = 0.0
            retry = self._run()
            retry.iterations += result.iterations
            retry.solve_time += result.solve_time
            retry.qp_failures += result.qp_failures
            if retry.success:
                retry.message = f"recovered after: {result.message}"
            result = retry
        return result

    def _call_update(self, ptr: Any, size: int, mode: str) -> None:
        """The custom C update; a non-zero return (buffer too short) is an error."""
        code = int(self._update(self._capsule, ptr, size))
        if code != 0:
            raise SolverError(f"acados custom update ({mode}) returned {code}: the data "
                              f"buffer of {size} doubles does not fit the generated solver "
                              f"in {self.directory}")

    def _run(self) -> SolveResult:
        n, nx, nu = self.steps, self.nx, self.n_inputs
        self._call_update(self._set_ptr, self._set_buf.size, "set")
        start = time.perf_counter()
        status = int(self._solve_c(self._capsule))
        wall = time.perf_counter() - start
        self._call_update(self._get_ptr, self._get_buf.size, "get")
        out = self._get_buf
        split = 1 + (n + 1) * nx
        stats = split + n * nu
        result = self.make_result(
            out[1:split].reshape(n + 1, nx), out[split:stats].reshape(n, nu),
            solver_ok=status == 0, status=status,
            message=_STATUS.get(status, f"acados status {status}"),
            iterations=int(out[stats + 1]),
            solve_time=float(out[stats]) if out[stats] > 0 else wall,
            slacks=out[stats + 2:], finite=bool(np.isfinite(out[1:stats]).all()))
        result.qp_failures = int(status == QP_FAILURE)
        self._dirty = status in (1, QP_FAILURE) or not result.finite
        return result


def _use_installed_libraries(json_file: Path, lib_path: str) -> None:
    """Point a cached solver's description at this installation's acados libraries.

    acados loads ``libacados`` from the path recorded when the solver was generated;
    the entry may come from another installation of the same version (another virtual
    environment, perhaps since removed). Call under the entry's build lock."""
    description = json.loads(json_file.read_text())
    if description.get("acados_lib_path") == lib_path:
        return
    description["acados_lib_path"] = lib_path
    fresh = json_file.with_name(json_file.name + f".{os.getpid()}")
    fresh.write_text(json.dumps(description, indent=4))
    os.replace(fresh, json_file)


@contextlib.contextmanager
def _interruptible_system() -> Iterator[None]:
    """``os.system`` that a Ctrl-C interrupts, while acados renders its templates.

    acados runs its template renderer with ``os.system``, which ignores SIGINT in the
    calling process while it waits: a Ctrl-C then killed only the renderer, acados
    reported a failed rendering and the run ended with a build error (exit 2) instead
    of the interrupt (exit 130). In its place a shell child that the caller waits for
    with :func:`subprocess.run`, so that the KeyboardInterrupt reaches the caller.
    """
    original = os.system

    def system(command: str) -> int:
        done = subprocess.run(command, shell=True, check=False)
        if done.returncode < 0:  # killed by a signal, as os.system reports it
            return -done.returncode
        return done.returncode << 8

    os.system = system  # type: ignore[assignment]
    try:
        yield
    finally:
        os.system = original
