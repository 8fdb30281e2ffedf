"""``vesselmpc sil``: software in the loop over localhost sockets.

This process simulates the scenario's world (:class:`vesselmpc.sim.world.Plant`: the
own ship's plant, its environment and the targets) on a clock ``time_factor`` times
the wall clock, and ``vesselmpc live`` of the same scenario runs as a child process
(its own planner process under it). Every ``SENSOR_INTERVAL`` s the simulator sends
the own ship's sensor sentences (:mod:`vesselmpc.nmea.sensors_out`, GNSS time = the
AIS link's epoch + sim time) and the AIS sentences due (the targets as AIVDM through
:class:`vesselmpc.ais.link.AisLink`, encoded by pyais, impaired as the scenario's
``[target_link]`` says) to the child's input; it applies each ``$PVMC,CMD`` from the
child's output from the next plant step (``plant.dt``) on. With ``[intent]`` the
targets' route messages go out with their AIS (``!AIVDM``, :mod:`vesselmpc.sim.intent`),
and the child's ``BBM``/``ABM`` sentences are what a transponder would transmit: read
back, made into the AIS message of the own MMSI and delivered to the targets' planners
(:func:`vesselmpc.nmea.binary.transponder_sentences`). Before the clock starts
it sends the first sentences and waits for the first command. At the end the child
gets SIGINT; its ``steps.jsonl`` and the simulator's fine grid make the run's
record (:func:`vesselmpc.sim.runner.assemble_record`), summarised by
:func:`vesselmpc.evaluation.summary.run_summary` as ``vesselmpc run`` is. Stopped
early (``stop``: Ctrl-C or SIGTERM in ``vesselmpc sil``), the same happens with the
time simulated so far.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.ais.link import AisLink, LinkConfig, link_ships
from vesselmpc.errors import ConfigError, VesselMPCError
from vesselmpc.live.sil_record import sil_record
from vesselmpc.live.sockets import SentenceLog
from vesselmpc.nmea.binary import BinaryReader, transponder_sentences
from vesselmpc.nmea.orders import Command, parse_command
from vesselmpc.nmea.sensors_out import sensor_sentences
from vesselmpc.scenario.live import LiveConfig
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim import build
from vesselmpc.sim.intent import IntentExchange, broadcast_plans, build_exchange
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.world import Plant

SENSOR_INTERVAL = 1.0
"""s (sim) between the own ship's sensor sentences (a 1 Hz GNSS receiver)."""
READY_TIMEOUT = 900.0
"""s (wall) the child may take to come up (acados generates its solver once)."""
STOP_TIMEOUT = 60.0
"""s (wall) the child may take to stop after SIGINT."""


def _free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class _Link:
    """The simulator's two sockets to the child: sentences out, commands in."""

    def __init__(self, transport: str) -> None:
        self.transport = transport
        self.in_port = _free_port(socket.SOCK_STREAM if transport == "tcp" else socket.SOCK_DGRAM)
        self.out_port = _free_port(socket.SOCK_STREAM if transport == "tcp" else socket.SOCK_DGRAM)
        self._send: socket.socket | None = None
        self._recv: socket.socket | None = None
        self._buffer = b""
        if transport == "udp":
            self._send = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._recv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._recv.bind(("127.0.0.1", self.out_port))
            self._recv.setblocking(False)

    def endpoints(self) -> tuple[str, str]:
        """The child's ``live.inputs`` and ``live.outputs``."""
        if self.transport == "udp":
            return f"udp://127.0.0.1:{self.in_port}", f"udp://127.0.0.1:{self.out_port}"
        return (f"tcp-server://127.0.0.1:{self.in_port}",
                f"tcp-server://127.0.0.1:{self.out_port}")

    def connect(self) -> None:
        """TCP: connect to the child's two servers (it listens once it is up)."""
        if self.transport != "tcp":
            return
        self._send = socket.create_connection(("127.0.0.1", self.in_port), timeout=5.0)
        self._recv = socket.create_connection(("127.0.0.1", self.out_port), timeout=5.0)
        self._recv.setblocking(False)

    def send(self, lines: Sequence[str]) -> None:
        if not lines or self._send is None:
            return
        data = "".join(f"{line}\r\n" for line in lines).encode("ascii")
        if self.transport == "udp":
            self._send.sendto(data, ("127.0.0.1", self.in_port))
        else:
            self._send.sendall(data)

    def received(self) -> list[str]:
        """Every line that has arrived (never blocks)."""
        if self._recv is None:
            return []
        while True:
            try:
                data = self._recv.recv(65535)
            except (BlockingIOError, InterruptedError):
                break
            if not data:
                break
            self._buffer += data if data.endswith(b"\n") or self.transport == "tcp" \
                else data + b"\n"
        *lines, self._buffer = self._buffer.split(b"\n")
        return [line.decode("ascii", "replace").strip() for line in lines if line.strip()]

    def close(self) -> None:
        for sock in (self._send, self._recv):
            if sock is not None:
                sock.close()


def _wait_ready(child: subprocess.Popen[bytes], stderr: Path, stop: threading.Event) -> None:
    end = time.monotonic() + READY_TIMEOUT
    while time.monotonic() < end:
        if stop.is_set():
            raise KeyboardInterrupt  # asked to stop before anything was simulated
        text = stderr.read_text(errors="replace") if stderr.exists() else ""
        if "listening on" in text:
            return
        if child.poll() is not None:
            lines = [ln for ln in text.splitlines() if ln.startswith("error:")]
            raise VesselMPCError(lines[-1].removeprefix("error: ") if lines else
                                 f"vesselmpc live ended with {child.returncode}: {text[-400:]}")
        time.sleep(0.05)
    raise VesselMPCError("vesselmpc live did not come up")


def _stop(child: subprocess.Popen[bytes]) -> int:
    """SIGINT, then wait; kill if it hangs (counted as a failure by the caller)."""
    if child.poll() is None:
        child.send_signal(signal.SIGINT)
    try:
        return child.wait(STOP_TIMEOUT)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
        return -9


@dataclass(frozen=True)
class SilRun:
    """The result of :func:`run_sil`.

    Attributes:
        record: the run's record (up to the stop when interrupted).
        live: the child's summary (its ``summary.json``).
        interrupted: the run was stopped (``stop`` set) before the scenario's end;
            the record then covers the sim time simulated until then.
    """

    record: SimulationRecord
    live: dict[str, Any]
    interrupted: bool


def run_sil(source: str | Path, overrides: Sequence[str], time_factor: float, run_dir: Path,
            backend: str | None = None, transport: str = "udp",
            stop: threading.Event | None = None) -> SilRun:
    """Simulate ``source`` with ``vesselmpc live`` in the loop.

    ``stop`` (set from a signal handler, say) ends the paced loop at its next plant
    step: the child is stopped as at the end and the record covers the time simulated
    so far. Set before the first plant step, it raises :class:`KeyboardInterrupt`
    (nothing to record).
    """
    stop = stop if stop is not None else threading.Event()
    scenario = load_scenario(source, overrides)
    if time_factor <= 0.0 or not np.isfinite(time_factor):
        raise ConfigError("--time-factor", f"must be a positive number, got {time_factor!r}")
    world = Plant(scenario, backend)
    run_dir.mkdir(parents=True, exist_ok=True)
    link = _Link(transport)
    inputs, outputs = link.endpoints()
    live_dir = run_dir / "live"
    cmd = [sys.executable, "-m", "vesselmpc", "live", str(source), "--out", str(live_dir),
           "--time-factor", repr(time_factor), "--json"]
    for item in (*overrides, f'live.inputs=["{inputs}"]', f'live.outputs=["{outputs}"]'):
        cmd += ["--set", item]
    if backend is not None:
        cmd += ["--backend", backend]
    stderr = run_dir / "live_stderr.log"
    log = SentenceLog(run_dir / "sil_nmea.log")
    with stderr.open("wb") as err, (run_dir / "live_stdout.json").open("wb") as out:
        # a Ctrl-C at the terminal reaches the child too (one process group): it
        # stops and writes its steps, and this process keeps the record so far
        child = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                 env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        _wait_ready(child, stderr, stop)
        link.connect()
        log_fine, exchange = _simulate(scenario, world, link, log, time_factor, stop)
    finally:
        code = _stop(child)
        link.close()
        log.close()
    if code not in (0, 130):
        raise VesselMPCError(f"vesselmpc live ended with {code} (see {stderr})")
    if not log_fine["t"]:
        raise KeyboardInterrupt  # stopped before the first plant step
    rows = [json.loads(line) for line in (live_dir / "steps.jsonl").read_text().splitlines()]
    planner = json.loads((live_dir / "planner.json").read_text())
    summary = json.loads((live_dir / "summary.json").read_text())
    record = sil_record(scenario, world, rows, log_fine, planner,
                        backend or scenario.controller.backend,
                        None if exchange is None else _intent_record(exchange, summary))
    return SilRun(record=record, live=summary, interrupted=stop.is_set())


def _intent_record(exchange: IntentExchange, live: dict[str, Any]) -> dict[str, Any]:
    """The run's intent record: the targets' messages (here) and the own ship's and
    what its planner made of the targets' routes (the child's summary)."""
    record = exchange.record()
    own = live.get("intent", {})
    record["ships"]["own ship"].update(messages=own.get("messages_sent", 0),
                                       sentences=own.get("sentences_sent", 0))
    record["targets"] = own.get("targets", record["targets"])
    record["live"] = {key: value for key, value in own.items() if key != "targets"}
    return record


def _simulate(scenario: Scenario, world: Plant, link: _Link, log: SentenceLog,
              time_factor: float, stop: threading.Event
              ) -> tuple[dict[str, list[Any]], IntentExchange | None]:
    """The paced loop, until the scenario's end or ``stop``; the fine grid (``t``,
    ``x``, ``tau``, ``w`` segments) and the intent exchange (None without
    ``[intent]``)."""
    frame = scenario.frame()
    # the scenario's AIS link (as `vesselmpc run` builds it), else an unimpaired one
    ais = build.build_link(scenario, world.targets) or AisLink(
        frame, link_ships(world.targets, classes=[t.ais_class for t in scenario.targets]),
        LinkConfig())
    epoch = ais.config.epoch
    exchange = build_exchange(scenario, world.targets, ais, None, own_ship=False)
    own_mmsi = (scenario.live or LiveConfig()).own_station()
    binary = BinaryReader()
    dt = world.simulator.dt
    per_sample = max(1, round(world.sample_time / dt))
    n_fine = max(1, round(scenario.scenario.duration / dt))
    every = max(1, round(SENSOR_INTERVAL / dt))
    fine: dict[str, list[Any]] = {"t": [], "x": [], "tau": [], "w": []}
    tau = np.zeros(2)
    last_step = -1

    def sentences(t: float) -> None:
        lines = sensor_sentences(frame, world.state, epoch + t)
        lines += ais.arrivals(t)
        link.send(lines)
        log.write(">", lines, time.monotonic())

    def commands(t: float) -> None:
        nonlocal tau, last_step
        for line in link.received():
            log.write("<", [line], time.monotonic())
            got: Command | None = parse_command(line)
            if got is not None and got.step >= last_step:
                last_step = got.step
                tau = np.array([got.tau_u, got.tau_r])
            elif exchange is not None and line.startswith("!"):  # the own transponder
                message = binary.feed(line)
                if message is not None:
                    exchange.from_own_ship(t, transponder_sentences(message, own_mmsi,
                                                                    own=False))

    sentences(0.0)
    end = time.monotonic() + READY_TIMEOUT
    while last_step < 0 and time.monotonic() < end and not stop.is_set():
        time.sleep(0.002)
        commands(0.0)
    if stop.is_set():
        return fine, exchange
    if last_step < 0:
        raise VesselMPCError("vesselmpc live sent no command")
    start = time.monotonic()
    for i in range(n_fine):
        t = i * dt
        last = i == n_fine - 1 or stop.is_set()
        if i > 0 and i % every == 0:
            sentences(t)
        commands(t)
        on_sample = exchange is not None and i % per_sample == 0
        if on_sample and exchange is not None:  # the own ship's routes to the targets
            exchange.receive(t)
        segment = world.advance(tau, dt)
        if on_sample and exchange is not None:  # the targets' plans of time t go out
            broadcast_plans(exchange, t, None, world.targets)
        for key, kept in fine.items():
            values = getattr(segment, key)
            kept.append(values if last else values[:-1])
        if last:
            break
        pause = start + (t + dt) / time_factor - time.monotonic()
        if pause > 0.0:
            time.sleep(pause)
    return fine, exchange
