"""The generated-solver cache key (no solver is built here)."""

from __future__ import annotations

import os

import pytest

from vesselmpc.control.backends.acados_backend import solver_name

OPTIONS = {"nlp_solver": "SQP_RTI", "max_iter": 1}


def test_a_solver_built_against_other_acados_libraries_is_not_reused() -> None:
    # a cached solver loads the libraries of the installation it was built in: built in
    # a virtual environment since removed, it cannot be loaded
    here = solver_name("d", OPTIONS, "f", "/venv-a/acados/install/lib")
    assert here != solver_name("d", OPTIONS, "f", "/venv-b/acados/install/lib")
    assert here == solver_name("d", dict(OPTIONS), "f", "/venv-a/acados/install/lib")


@pytest.mark.parametrize("changed", ["digest", "options", "fingerprint"])
def test_the_problem_and_options_change_the_name(changed: str) -> None:
    parts = {"digest": "d", "options": OPTIONS, "fingerprint": "f"}
    other = dict(parts)
    other[changed] = {"nlp_solver": "SQP", "max_iter": 1} if changed == "options" else "x"
    lib = "/venv/lib"
    assert solver_name(parts["digest"], parts["options"], parts["fingerprint"], lib) \
        != solver_name(other["digest"], other["options"], other["fingerprint"], lib)


def test_the_library_directory_is_the_installed_one() -> None:
    acados = pytest.importorskip("acados")
    from vesselmpc.control.acados_env import library_dir

    assert library_dir() == os.path.realpath(acados.LIB_DIR)
    assert os.path.isfile(os.path.join(library_dir(), "libacados.so"))
