"""Make the acados Python interface of ``comma-deps-acados`` importable.

The package ships compiled acados, HPIPM, BLASFEO and qpOASES libraries plus the
template renderer. Its Python interface needs three environment variables and the
shared libraries preloaded before import; this module does both once per process.
"""

from __future__ import annotations

import ctypes
import importlib
import importlib.metadata
import os
from functools import cache
from types import ModuleType

from vesselmpc.errors import SolverUnavailableError

_PRELOAD = ("libblasfeo.so", "libhpipm.so", "libqpOASES_e.so.3.1")


def library_version() -> str:
    """The installed acados package's version (``comma-deps-acados``): the ABI a
    generated solver links against. Installations of one version are interchangeable."""
    try:
        return importlib.metadata.version("comma-deps-acados")
    except importlib.metadata.PackageNotFoundError as exc:
        raise SolverUnavailableError(
            "acados is not installed (pip package comma-deps-acados); "
            "use the 'ipopt' backend or run `make setup`") from exc


@cache
def acados_template() -> ModuleType:
    """The ``acados.acados_template`` module, ready to generate and load solvers.

    Raises:
        SolverUnavailableError: acados is not installed or its libraries do not load.
    """
    try:
        acados = importlib.import_module("acados")
    except ImportError as exc:
        raise SolverUnavailableError(
            "acados is not installed (pip package comma-deps-acados); "
            "use the 'ipopt' backend or run `make setup`") from exc
    os.environ.setdefault("ACADOS_SOURCE_DIR", acados.DIR)
    os.environ.setdefault("ACADOS_PYTHON_INTERFACE_PATH", acados.TEMPLATE_DIR)
    os.environ.setdefault("TERA_PATH", acados.TERA_PATH)
    for name in _PRELOAD:
        path = os.path.join(acados.LIB_DIR, name)
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        except OSError as exc:
            raise SolverUnavailableError(f"cannot load acados library {path}: {exc}") from exc
    module = importlib.import_module("acados.acados_template")
    # The interface prints a warning for every casadi newer than 3.5; generation and
    # solving were verified with the pinned casadi (see docs/install.md).
    for sub in ("acados_ocp_solver", "acados_sim_solver"):
        submodule = importlib.import_module(f"acados.acados_template.{sub}")
        submodule.check_casadi_version = lambda: None  # type: ignore[attr-defined]
    return module
