"""``vesselmpc live`` on real localhost sockets: sensor loss leads to the fail-safe and
its alarm and the controller resumes; hostile input is counted and bounded while the
steps go on; SIGINT or SIGTERM stops it cleanly with its planner process."""

from __future__ import annotations

import json
import math
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import psutil
import pytest

from vesselmpc.ais.encoder import position_sentences
from vesselmpc.ais.link import DEFAULT_EPOCH
from vesselmpc.geodesy import LocalFrame
from vesselmpc.live.runtime import LiveRuntime
from vesselmpc.nmea.orders import parse_command
from vesselmpc.nmea.sensors_out import sensor_sentences
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados]
FACTOR = 10.0


def _port(kind: int = socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class _Ship:
    """The sensors of a ship on a straight line, sent to the live input; the live
    output collected."""

    def __init__(self, frame: LocalFrame, in_port: int, out_port: int,
                 ais_port: int | None = None) -> None:
        self.frame = frame
        self.address = ("127.0.0.1", in_port)
        self.ais_address = ("127.0.0.1", ais_port or in_port)
        self.send_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.recv_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.recv_sock.bind(("127.0.0.1", out_port))
        self.recv_sock.settimeout(0.05)
        self.lines: list[str] = []

    def fix(self, t: float) -> None:
        psi = math.radians(45.0)
        state = np.array([5.5814 * t * math.cos(psi), 5.5814 * t * math.sin(psi), psi,
                          5.5814, 0.0, 0.0])
        self.send([*sensor_sentences(self.frame, state, DEFAULT_EPOCH + t)])

    def send(self, lines: list[str] | list[bytes], ais: bool = False) -> None:
        data = b"".join((ln.encode() if isinstance(ln, str) else ln) + b"\r\n" for ln in lines)
        self.send_sock.sendto(data, self.ais_address if ais else self.address)

    def collect(self) -> None:
        try:
            while True:
                data = self.recv_sock.recv(65535)
                self.lines += data.decode("ascii").split("\r\n")
        except TimeoutError:
            return

    def wait_for(self, pattern: str, timeout: float = 60.0, sending_from: float | None = None,
                 ) -> float | None:
        """Collect until a line contains ``pattern`` (sending fixes from the GNSS time
        ``sending_from`` on at the live pace meanwhile); the GNSS time reached."""
        start = time.monotonic()
        t = sending_from
        while time.monotonic() - start < timeout:
            if t is not None:
                self.fix(t)
                t += 1.0
            self.collect()
            if any(pattern in ln for ln in self.lines):
                return t
            time.sleep(1.0 / FACTOR - 0.05)
        raise AssertionError(f"no {pattern!r} in the output: {self.lines[-20:]}")

    def close(self) -> None:
        self.send_sock.close()
        self.recv_sock.close()


@pytest.fixture
def live(tmp_path: Path) -> Iterator[tuple[LiveRuntime, _Ship, threading.Event]]:
    in_port, out_port, ais_port = _port(), _port(), _port()
    scenario = load_scenario(resolve_scenario("multi_target"), [
        f'live.inputs=["udp://127.0.0.1:{in_port}", "udp://127.0.0.1:{ais_port}"]',
        f'live.outputs=["udp://127.0.0.1:{out_port}"]', "live.fix_timeout=1.5",
        # on the 5 s step grid, at least one step dead-reckons (age 1.5..9 s) before
        # the fail-safe, whenever the fixes stop
        "live.dead_reckoning=9", "live.max_tracks=50", "live.max_line_rate=1000",
        'live.planner="inline"'])
    ship = _Ship(scenario.frame(), in_port, out_port, ais_port)
    runtime = LiveRuntime(scenario, tmp_path / "run", FACTOR)
    stop = threading.Event()
    thread = threading.Thread(target=runtime.run, args=(stop,), daemon=True)
    thread.start()
    yield runtime, ship, stop
    stop.set()
    thread.join(30.0)
    ship.close()
    assert not thread.is_alive()


def test_sensor_loss_dead_reckons_then_fails_safe_with_alarms_and_resumes(
        live: tuple[LiveRuntime, _Ship, threading.Event]) -> None:
    runtime, ship, _ = live
    t = ship.wait_for(",O*", sending_from=0.0)  # a command of this step's own solve
    assert t is not None
    ship.lines.clear()
    ship.wait_for(",003,A,")  # no fixes: sensor lost, dead reckoning
    ship.wait_for(",002,A,")  # then the fail-safe
    fail_safe = [c for c in map(parse_command, ship.lines) if c is not None
                 and c.status == "fail_safe"]
    assert fail_safe, "no fail-safe command"
    assert fail_safe[0].t - t >= 9.0 - 1.0  # only after the dead-reckoning time
    ship.lines.clear()
    ship.wait_for(",002,V,", sending_from=fail_safe[-1].t + 2.0)  # fixes back: cleared
    ship.wait_for(",O*", sending_from=fail_safe[-1].t + 8.0)  # and solving again
    assert runtime.counts["fail_safe_steps"] >= 1
    assert runtime.counts["dead_reckoning_steps"] >= 1


def test_hostile_input_is_counted_and_bounded_while_the_steps_go_on(
        live: tuple[LiveRuntime, _Ship, threading.Event]) -> None:
    runtime, ship, _ = live
    t = ship.wait_for(",O*", sending_from=0.0)
    assert t is not None
    steps = runtime.counts["steps"]
    rss = psutil.Process().memory_info().rss
    ais = [s.encode() for i in range(3000) for s in
           position_sentences(200_000_000 + i, 58.76 + (i % 100) * 1e-3, 10.49, 3.0, 0.5,
                              0.5, i % 60)]
    hostile = [b"\xff\xfe\x00garbage", b"$GPGGA," + b"9" * 5000, b"$GPGGA,1,2,3*00",
               b"!AIVDM,1,1,,A,13u?etPv2;0n:dDPwUM1U1Cb069D,0*00"]
    end = time.monotonic() + 2.0
    next_fix = time.monotonic()
    while time.monotonic() < end:  # about 10,000 sentences a second on the AIS port
        for i in range(0, len(ais), 100):
            ship.send(hostile + ais[i:i + 96], ais=True)
            time.sleep(0.01)
            if time.monotonic() >= next_fix:  # the GNSS at 1 Hz on its own port
                ship.fix(t)
                t += 1.0
                next_fix += 1.0 / FACTOR
            if time.monotonic() >= end:
                break
    ship.wait_for(",O*", sending_from=t)
    summary = runtime.summary()
    inputs = summary["inputs"]
    assert runtime.counts["steps"] > steps + 2  # it kept stepping through the flood
    assert inputs["dropped"] > 0 and inputs["over_long"] > 0 and inputs["malformed"] > 0
    assert inputs["bad_checksum"] > 0
    assert summary["tracker"]["tracks"] <= 50 and summary["tracker"]["evicted"] > 0
    assert psutil.Process().memory_info().rss - rss < 200e6


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_live_cleanly_with_its_planner(tmp_path: Path,
                                                      stop: signal.Signals) -> None:
    in_port, out_port = _port(), _port()
    run = tmp_path / "run"
    child = subprocess.Popen(
        [sys.executable, "-m", "vesselmpc", "live", "multi_target", "--out", str(run),
         "--json", "--set", f'live.inputs=["udp://127.0.0.1:{in_port}"]',
         "--set", f'live.outputs=["udp://127.0.0.1:{out_port}"]'],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        ship = _Ship(LocalFrame(58.76, 10.49), in_port, out_port)
        end = time.monotonic() + 300
        while not (run / "live.log").exists() or "listening" not in (
                run / "live.log").read_text():
            assert child.poll() is None and time.monotonic() < end, child.stderr
            time.sleep(0.1)
        ship.wait_for("PVMC,CMD", sending_from=0.0)
        family = psutil.Process(child.pid).children(recursive=True)
        assert family, "the planner runs in its own process"
        child.send_signal(stop)
        out, err = child.communicate(timeout=60)
        ship.close()
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err
    assert b"Traceback" not in err
    _, alive = psutil.wait_procs(family, timeout=10)
    assert not alive
    summary = json.loads(out)
    assert summary["steps"] >= 1
    logged = (run / "nmea.log").read_text().splitlines()
    assert any(" < $GPGGA" in ln for ln in logged) and any(" > $PVMC,CMD" in ln for ln in logged)
    assert json.loads((run / "summary.json").read_text())["steps"] == summary["steps"]


def test_a_restart_resumes_the_run_clock(tmp_path: Path) -> None:
    in_port, out_port = _port(), _port()
    overrides = [f'live.inputs=["udp://127.0.0.1:{in_port}"]',
                 f'live.outputs=["udp://127.0.0.1:{out_port}"]', 'live.planner="inline"']
    scenario = load_scenario(resolve_scenario("multi_target"), overrides)
    ship = _Ship(scenario.frame(), in_port, out_port)
    try:
        for resume, start in ((False, 0.0), (True, 100.0)):
            runtime = LiveRuntime(scenario, tmp_path / "run", FACTOR, resume=resume)
            stop = threading.Event()
            thread = threading.Thread(target=runtime.run, args=(stop,), daemon=True)
            thread.start()
            ship.lines.clear()
            ship.wait_for("PVMC,CMD", sending_from=start)
            stop.set()
            thread.join(30.0)
            assert not thread.is_alive()
            first = next(c for c in map(parse_command, ship.lines) if c is not None)
            # resumed: the clock of the first run goes on (GNSS time 100 s is t = 100 s)
            assert first.t == pytest.approx(start, abs=5.0)
            assert first.step == round(first.t / 5.0)
    finally:
        ship.close()
    steps = (tmp_path / "run" / "steps.jsonl").read_text().splitlines()
    assert json.loads(steps[-1])["t"] >= 100.0 - 5.0
