"""The layer contract of docs/architecture.md: import-linter keeps it; it names every package."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "vesselmpc"


def _layers() -> list[set[str]]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (contract,) = config["contracts"]
    assert contract["type"] == "layers"
    return [{name.strip().removeprefix("vesselmpc.") for name in re.split(r"[|:]", layer)}
            for layer in contract["layers"]]


def test_import_linter_keeps_the_layer_contract() -> None:
    lint = Path(sys.executable).with_name("lint-imports")
    done = subprocess.run([str(lint), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "1 kept, 0 broken" in done.stdout


def test_every_package_and_module_of_vesselmpc_stands_in_one_layer() -> None:
    named = [name for layer in _layers() for name in layer]
    assert len(named) == len(set(named)), "a package is named in two layers"
    present = {p.name.removesuffix(".py") for p in SRC.iterdir()
               if (p.suffix == ".py" and p.name != "__init__.py")
               or (p.is_dir() and (p / "__init__.py").exists())}
    assert present - set(named) == set(), "add these to the contract and docs/architecture.md"
    assert set(named) - present == set(), "the contract names packages that do not exist"


def test_geometry_is_below_control_and_the_planner_above_it() -> None:
    order = [next(i for i, layer in enumerate(_layers()) if name in layer)
             for name in ("planning", "control", "colav")]
    assert order == sorted(order), "import-linter lists the highest layer first"
    assert not (SRC / "colav" / "planner.py").exists()


def test_the_run_is_measured_above_the_loop_and_the_scenario_below_it() -> None:
    order = [next(i for i, layer in enumerate(_layers()) if name in layer)
             for name in ("campaign", "evaluation", "sim", "scenario")]
    assert order == sorted(order)
