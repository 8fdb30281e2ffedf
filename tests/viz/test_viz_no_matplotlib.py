"""The core package works without matplotlib; only ``vesselmpc.viz`` imports it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import vesselmpc

SCRIPT = r'''
import importlib.abc
import sys


class _Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(f"matplotlib is blocked in this test ({name})")
        return None


sys.meta_path.insert(0, _Block())
try:
    import matplotlib  # noqa: F401
except ImportError:
    pass
else:
    raise SystemExit("the blocker does not work")

import vesselmpc
import vesselmpc.cli
import vesselmpc.control
import vesselmpc.scenario.loader
import vesselmpc.sim.runner
import vesselmpc.evaluation.summary
import vesselmpc.viz  # the package itself imports matplotlib lazily
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.runner import run_scenario
from vesselmpc.evaluation.summary import run_summary

vesselmpc.cli.build_parser()
scenario = load_scenario(resolve_scenario("tracking_straight"), ["scenario.duration=50"])
record = run_scenario(scenario)
summary = run_summary(record)
assert summary["steps"] == 10, summary
assert not any(m == "matplotlib" or m.startswith("matplotlib.") for m in sys.modules)
print("OK", summary["steps"])
'''


@pytest.mark.slow
@pytest.mark.acados
def test_closed_loop_runs_with_matplotlib_blocked(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          cwd=tmp_path, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().endswith("OK 10")


def test_only_viz_imports_matplotlib() -> None:
    root = Path(vesselmpc.__file__).parent
    pattern = re.compile(r"^\s*(import matplotlib|from matplotlib)", re.MULTILINE)
    offenders = [p.relative_to(root).as_posix() for p in root.rglob("*.py")
                 if pattern.search(p.read_text(encoding="utf-8"))
                 and p.relative_to(root).parts[0] != "viz"]
    assert offenders == []
    assert pattern.search((root / "viz" / "style.py").read_text())
