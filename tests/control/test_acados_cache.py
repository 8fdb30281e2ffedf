"""The generated-solver cache: its key, and entries built by another installation."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vesselmpc.control.backends.acados_backend import _use_installed_libraries, solver_name

OPTIONS = {"nlp_solver": "SQP_RTI", "max_iter": 1}


@pytest.mark.parametrize("changed", ["digest", "options", "fingerprint", "version"])
def test_the_problem_options_and_acados_version_change_the_name(changed: str) -> None:
    parts = {"digest": "d", "options": OPTIONS, "fingerprint": "f", "version": "0.2.2"}
    other = dict(parts)
    other[changed] = {"nlp_solver": "SQP", "max_iter": 1} if changed == "options" else "x"
    assert solver_name(*parts.values()) != solver_name(*other.values())  # type: ignore[arg-type]
    assert solver_name(*parts.values()) == solver_name(*dict(parts).values())  # type: ignore[arg-type]


def test_an_entry_of_another_installation_loads_this_ones_libraries(tmp_path: Path) -> None:
    # acados loads libacados from the path recorded at generation: an entry built in a
    # virtual environment since removed failed to load ("cannot open shared object file")
    entry = tmp_path / "ocp.json"
    entry.write_text(json.dumps({"acados_lib_path": "/removed/venv/acados/install/lib",
                                 "dims": {"N": 3}}))
    _use_installed_libraries(entry, "/this/venv/acados/install/lib")
    description = json.loads(entry.read_text())
    assert description == {"acados_lib_path": "/this/venv/acados/install/lib", "dims": {"N": 3}}
    assert [p.name for p in tmp_path.iterdir()] == ["ocp.json"]  # no temporary left


@pytest.mark.slow
@pytest.mark.acados
def test_an_entry_built_by_a_removed_installation_is_reused(tmp_path: Path) -> None:
    pytest.importorskip("acados")
    import numpy as np

    from vesselmpc.control.backends import make_backend
    from vesselmpc.control.controller import NMPCController
    from vesselmpc.control.ocp import Horizon, OcpDescription
    from vesselmpc.guidance import VirtualVessel
    from vesselmpc.models import get_vessel

    spec = get_vessel("abdelaal2018")
    desc = OcpDescription(vessel=spec, limits=spec.limits, horizon=Horizon(steps=5))
    first = make_backend("acados", desc, cache_dir=tmp_path)
    entry = first.directory / "ocp.json"  # type: ignore[attr-defined]
    description = json.loads(entry.read_text())
    description["acados_lib_path"] = str(tmp_path / "removed-venv" / "lib")
    entry.write_text(json.dumps(description))
    built = entry.with_name("c_generated_code").stat().st_mtime_ns

    again = make_backend("acados", desc, cache_dir=tmp_path)  # loads, does not rebuild
    assert again.directory == first.directory  # type: ignore[attr-defined]
    assert entry.with_name("c_generated_code").stat().st_mtime_ns == built
    ref = VirtualVessel(spec, [0.0, 0.0, 0.0, 5.0, 0.0, 0.0], [120e3, 0.0], duration=400)
    x = ref.states(0.0)[0] + np.array([5.0, -3.0, 0.05, 0.2, 0.0, 0.0])
    params = NMPCController(desc, again, ref).stage_parameters(0.0, x, np.zeros(3))
    result = again.solve(x, params)
    assert result.finite and result.success
