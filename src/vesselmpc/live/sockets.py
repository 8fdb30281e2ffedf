"""UDP and TCP endpoints for NMEA lines, bounded everywhere, and the sentence log.

:class:`LineInputs` reads every input endpoint in one thread (a selector): datagrams
and streams split into lines, a line longer than
:data:`~vesselmpc.nmea.reader.MAX_LINE` cut there (the reader counts it over-long
and the rest of it is skipped), at most ``max_line_rate`` lines per second per
endpoint (more are dropped and counted), at most :data:`MAX_CLIENTS` clients per
``tcp-server``; a ``tcp`` client reconnects every :data:`RECONNECT` s. Each line goes
to a callback with its arrival time (``time.monotonic()``), and another callback
follows each datagram or read (a GNSS receiver's sentences of one fix come
together). :class:`LineOutputs`
writes without ever blocking the step: a client that cannot take a line loses it
(counted). :class:`SentenceLog` keeps every line read and written.
"""

from __future__ import annotations

import contextlib
import selectors
import socket
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from vesselmpc.errors import ConfigError
from vesselmpc.nmea.reader import MAX_LINE
from vesselmpc.scenario.live import parse_endpoint

MAX_CLIENTS = 16
"""Most clients of one ``tcp-server`` endpoint."""
RECONNECT = 1.0
"""s between connection attempts of a ``tcp`` endpoint."""
RECEIVE_BUFFER = 1 << 20
"""Bytes of a UDP input's receive buffer asked for (the kernel may grant less)."""
LineHandler = Callable[[bytes, float], None]


@dataclass
class InputCounts:
    """Lines dropped above the rate limit, connections refused (clients beyond
    :data:`MAX_CLIENTS`) and connections made."""

    dropped: int = 0
    refused: int = 0
    connections: int = 0


class _Splitter:
    """Bytes of a stream to lines, each at most ``MAX_LINE + 1`` bytes (one byte more
    marks it over-long), bounded by a token bucket of ``rate`` lines per s."""

    def __init__(self, rate: int, counts: InputCounts) -> None:
        self._buffer = b""
        self._skipping = False
        self._rate = float(rate)
        self._tokens = float(rate)
        self._last = time.monotonic()
        self._counts = counts

    def lines(self, data: bytes, now: float) -> list[bytes]:
        self._tokens = min(self._rate, self._tokens + (now - self._last) * self._rate)
        self._last = now
        out = []
        parts = (self._buffer + data).split(b"\n")
        self._buffer = parts.pop()
        for part in parts:
            if self._skipping:  # the rest of an over-long line
                self._skipping = False
                continue
            out.append(part[:MAX_LINE + 1])
        if len(self._buffer) > MAX_LINE:
            if not self._skipping:
                out.append(self._buffer[:MAX_LINE + 1])
            self._skipping = True
            self._buffer = b""
        kept = []
        for line in out:
            if self._tokens >= 1.0:
                self._tokens -= 1.0
                kept.append(line)
            else:
                self._counts.dropped += 1
        return kept


def _bound_udp(host: str, port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    with contextlib.suppress(OSError):
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER)
    sock.bind((host, port))
    sock.setblocking(False)
    return sock


def _listening(host: str, port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(MAX_CLIENTS)
    sock.setblocking(False)
    return sock


def _opened(url: str, make: Callable[[str, int], socket.socket]) -> socket.socket:
    _, host, port = parse_endpoint(url)
    try:
        return make(host, port)
    except OSError as exc:
        raise ConfigError(url, f"cannot open: {exc.strerror or exc}") from None


class LineInputs:
    """Every input endpoint read by one thread; see the module docstring."""

    def __init__(self, endpoints: Sequence[str], handler: LineHandler, max_line_rate: int,
                 batch_done: Callable[[], None] | None = None) -> None:
        self.counts = InputCounts()
        self._handler = handler
        self._batch_done = batch_done
        self._rate = max_line_rate
        self._selector = selectors.DefaultSelector()
        self._clients: dict[str, list[socket.socket]] = {}
        self._connect_to: dict[str, tuple[str, int]] = {}
        self._next_connect: dict[str, float] = {}
        self._stop = threading.Event()
        try:
            for url in endpoints:
                scheme, host, port = parse_endpoint(url)
                if scheme == "udp":
                    sock = _opened(url, _bound_udp)
                    self._selector.register(sock, selectors.EVENT_READ,
                                            ("udp", url, _Splitter(self._rate, self.counts)))
                elif scheme == "tcp-server":
                    self._clients[url] = []
                    self._selector.register(_opened(url, _listening), selectors.EVENT_READ,
                                            ("listen", url, None))
                else:
                    self._connect_to[url] = (host, port)
                    self._next_connect[url] = 0.0
        except ConfigError:
            self.close()
            raise
        self._thread = threading.Thread(target=self._loop, name="vesselmpc-inputs",
                                        daemon=True)

    def start(self) -> None:
        self._thread.start()

    def _connect(self, now: float) -> None:
        connected = {key.data[1] for key in self._selector.get_map().values()
                     if key.data[0] == "stream-client"}
        for url, (host, port) in self._connect_to.items():
            if url in connected or now < self._next_connect[url]:
                continue
            self._next_connect[url] = now + RECONNECT
            try:
                sock = socket.create_connection((host, port), timeout=0.2)
            except OSError:
                continue
            sock.setblocking(False)
            self.counts.connections += 1
            self._selector.register(sock, selectors.EVENT_READ,
                                    ("stream-client", url, _Splitter(self._rate, self.counts)))

    def _loop(self) -> None:
        while not self._stop.is_set():
            self._connect(time.monotonic())
            for key, _ in self._selector.select(timeout=0.1):
                kind, url, splitter = key.data
                sock = key.fileobj
                if not isinstance(sock, socket.socket):
                    continue
                if kind == "listen":
                    self._accept(sock, url)
                    continue
                try:
                    data = sock.recv(65535)
                except (BlockingIOError, InterruptedError):
                    continue
                except OSError:
                    data = b""
                now = time.monotonic()
                if not data and kind != "udp":
                    self._drop(sock, url)
                    continue
                if kind == "udp":
                    data = data if data.endswith(b"\n") else data + b"\n"
                for line in splitter.lines(data, now):
                    self._handler(line, now)
                if self._batch_done is not None:
                    self._batch_done()

    def _accept(self, listener: socket.socket, url: str) -> None:
        try:
            sock, _ = listener.accept()
        except OSError:
            return
        if len(self._clients[url]) >= MAX_CLIENTS:
            self.counts.refused += 1
            sock.close()
            return
        sock.setblocking(False)
        self._clients[url].append(sock)
        self.counts.connections += 1
        self._selector.register(sock, selectors.EVENT_READ,
                                ("stream", url, _Splitter(self._rate, self.counts)))

    def _drop(self, sock: socket.socket, url: str) -> None:
        self._selector.unregister(sock)
        if sock in self._clients.get(url, []):
            self._clients[url].remove(sock)
        sock.close()

    def close(self) -> None:
        """Stop the thread and close every socket."""
        self._stop.set()
        thread = getattr(self, "_thread", None)
        if thread is not None and thread.is_alive():
            thread.join(2.0)
        for key in list(self._selector.get_map().values()):
            with contextlib.suppress(OSError):
                key.fileobj.close()  # type: ignore[union-attr]
        self._selector.close()


class _Output:
    def __init__(self, url: str) -> None:
        self.url = url
        self.scheme, host, port = parse_endpoint(url)
        self.address = (host, port)
        self.sock: socket.socket | None = None
        self.listener: socket.socket | None = None
        self.clients: list[socket.socket] = []
        self.next_connect = 0.0
        if self.scheme == "udp":
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
            self.sock.setblocking(False)
        elif self.scheme == "tcp-server":
            self.listener = _opened(url, _listening)


class LineOutputs:
    """Every output endpoint; :meth:`send` never blocks (module docstring)."""

    def __init__(self, endpoints: Sequence[str]) -> None:
        self.lost = 0
        """Lines a client or the network could not take."""
        self._outputs: list[_Output] = []
        self._lock = threading.Lock()
        try:
            for url in endpoints:
                self._outputs.append(_Output(url))
        except ConfigError:
            self.close()
            raise

    def send(self, lines: Sequence[str]) -> float:
        """Write ``lines`` (CR LF ended) to every endpoint; ``time.monotonic()`` after."""
        if not lines:
            return time.monotonic()
        data = "".join(f"{line}\r\n" for line in lines).encode("ascii")
        with self._lock:
            for out in self._outputs:
                self._send_one(out, data, len(lines))
        return time.monotonic()

    def _send_one(self, out: _Output, data: bytes, count: int) -> None:
        if out.scheme == "udp":
            if out.sock is None:
                return
            try:
                out.sock.sendto(data, out.address)
            except OSError:
                self.lost += count
            return
        if out.scheme == "tcp-server":
            self._accept(out)
            targets = out.clients
        else:
            self._connect(out)
            targets = [] if out.sock is None else [out.sock]
        for sock in list(targets):
            try:
                sent = sock.send(data)
                if sent < len(data):
                    self.lost += count
            except (BlockingIOError, InterruptedError):
                self.lost += count
            except OSError:
                self.lost += count
                sock.close()
                if sock in out.clients:
                    out.clients.remove(sock)
                else:
                    out.sock = None

    def _accept(self, out: _Output) -> None:
        while out.listener is not None and len(out.clients) < MAX_CLIENTS:
            try:
                sock, _ = out.listener.accept()
            except (BlockingIOError, InterruptedError, OSError):
                return
            sock.setblocking(False)
            out.clients.append(sock)

    def _connect(self, out: _Output) -> None:
        now = time.monotonic()
        if out.sock is not None or now < out.next_connect:
            return
        out.next_connect = now + RECONNECT
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setblocking(False)
        err = sock.connect_ex(out.address)
        if err not in (0, 115, 36):  # EINPROGRESS on Linux and macOS
            sock.close()
            return
        out.sock = sock

    def close(self) -> None:
        with self._lock:
            for out in self._outputs:
                for sock in [out.sock, out.listener, *out.clients]:
                    if sock is not None:
                        with contextlib.suppress(OSError):
                            sock.close()
            self._outputs.clear()


class SentenceLog:
    """Every line read and written, one per line: ``seconds direction line`` with
    the seconds since the log was opened (``time.monotonic()``), ``<`` in, ``>`` out."""

    def __init__(self, path: Path) -> None:
        self._file: TextIO = path.open("a", encoding="ascii", errors="backslashreplace")
        self._lock = threading.Lock()
        self._start = time.monotonic()
        self.path = path

    def write(self, direction: str, lines: Sequence[str | bytes], wall: float) -> None:
        stamp = f"{wall - self._start:.4f} {direction} "
        text = "".join(stamp + (line.decode("ascii", "backslashreplace")
                                if isinstance(line, bytes) else line).rstrip() + "\n"
                       for line in lines)
        with self._lock:
            if not self._file.closed:
                self._file.write(text)

    def close(self) -> None:
        with self._lock:
            self._file.flush()
            self._file.close()
