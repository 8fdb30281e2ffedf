"""``vesselmpc sil`` end to end: the world here, ``vesselmpc live`` as a child, over
localhost UDP and TCP; the record and the summary are those of ``run``."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vesselmpc.cli import main
from vesselmpc.sim.recording import SimulationRecord

pytestmark = [pytest.mark.slow, pytest.mark.acados]


@pytest.mark.parametrize("transport", ["udp", "tcp"])
def test_sil_crossing(transport: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sil"
    assert main(["sil", "crossing_ellipse", "--time-factor", "20", "--json", "--no-plots",
                 "--transport", transport, "--out", str(out),
                 "--set", "scenario.duration=120"]) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in ("min_distance_m", "collision", "domain_violations", "deadline_misses",
                "latency_ms", "steps"):
        assert key in summary
    assert set(summary["latency_ms"]) == {"median", "p99", "max"}
    assert summary["collision"] is False and summary["fail_safe_steps"] == 0
    record = SimulationRecord.load(out)
    assert len(record.t) >= 20
    # the ship went where the commands took it: along its 45 deg course at about 5.6 m/s
    travelled = float(np.hypot(*(record.fine_x[-1, :2] - record.fine_x[0, :2])))
    assert travelled == pytest.approx(120.0 * 5.58, rel=0.1)
    assert float(np.max(np.abs(record.tau[:, 0]))) > 0.0
    for name in ("sil_nmea.log", "live/nmea.log", "live/steps.jsonl", "record.npz",
                 "summary.json"):
        assert (out / name).exists(), name
    sent = (out / "sil_nmea.log").read_text()
    assert "> $GPGGA" in sent and "> !AIVDM" in sent and "< $PVMC,CMD" in sent


def test_sil_interrupted_keeps_the_run_so_far(tmp_path: Path) -> None:
    """SIGINT to `sil` mid-run: the steps simulated so far are summarised and written
    (``"interrupted": true``, exit 130), stdout is one JSON document and no child is
    left running."""
    out = tmp_path / "sil"
    proc = subprocess.Popen([sys.executable, "-m", "vesselmpc", "sil", "crossing_ellipse",
                             "--time-factor", "5", "--json", "--no-plots", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 600.0
    steps: list[Path] = []
    while time.monotonic() < deadline and proc.poll() is None:
        steps = list(tmp_path.glob(".sil.partial-*/live/steps.jsonl"))
        if steps and len(steps[0].read_text().splitlines()) >= 12:
            break
        time.sleep(0.2)
    assert steps and proc.poll() is None, "the run never got going"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 130, stderr.decode()
    summary = json.loads(stdout)
    assert summary["interrupted"] is True
    # stopped well before the scenario's end (1800 s: 360 steps of 5 s)
    assert 12 <= summary["steps"] < 300
    assert summary["collision"] is False
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["interrupted"] is True and on_disk["steps"] == summary["steps"]
    record = SimulationRecord.load(out)
    assert len(record.t) == summary["steps"]
    assert not list(tmp_path.glob(".sil.*")), "staging left behind"
    children = subprocess.run(["pgrep", "-f", str(out)], check=False, capture_output=True,
                              text=True)
    assert children.stdout.strip() == "", "a child process was left running"
