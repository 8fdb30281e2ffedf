"""Live endpoints on real localhost sockets: lines split and bounded, a flood dropped
and counted, outputs that never block, the sentence log."""

from __future__ import annotations

import socket
import time
from pathlib import Path

from vesselmpc.live.sockets import MAX_CLIENTS, LineInputs, LineOutputs, SentenceLog
from vesselmpc.nmea.reader import MAX_LINE


def _port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _until(condition, timeout: float = 10.0) -> bool:  # type: ignore[no-untyped-def]
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.01)
    return bool(condition())


def test_udp_lines_and_a_flood_is_dropped_and_counted() -> None:
    port = _port(socket.SOCK_DGRAM)
    got: list[bytes] = []
    batches: list[int] = []
    inputs = LineInputs([f"udp://127.0.0.1:{port}"], lambda line, wall: got.append(line),
                        max_line_rate=2000, batch_done=lambda: batches.append(len(got)))
    inputs.start()
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as out:
            out.sendto(b"$A*00\r\n$B*00", ("127.0.0.1", port))
            assert _until(lambda: len(got) == 2)
            assert got == [b"$A*00\r", b"$B*00"] and batches == [2]
            # 10,000 sentences a second: at most the rate passes, the rest is counted
            line = b"$GPGGA,flood*00\r\n" * 100
            start = time.monotonic()
            for _ in range(100):
                out.sendto(line, ("127.0.0.1", port))
                time.sleep(0.005)
            elapsed = time.monotonic() - start
            assert _until(lambda: inputs.counts.dropped > 0)
            time.sleep(0.5)
        passed = len(got) - 2
        assert passed + inputs.counts.dropped <= 10_000  # (the kernel may drop datagrams)
        assert passed <= 2000 + 2000 * (elapsed + 1.0)  # the bucket plus what refilled
    finally:
        inputs.close()


def test_tcp_server_cuts_over_long_lines_and_limits_clients() -> None:
    port = _port(socket.SOCK_STREAM)
    got: list[bytes] = []
    inputs = LineInputs([f"tcp-server://127.0.0.1:{port}"], lambda line, wall: got.append(line),
                        max_line_rate=10_000)
    inputs.start()
    clients = []
    try:
        first = socket.create_connection(("127.0.0.1", port))
        clients.append(first)
        first.sendall(b"x" * 5000)  # over-long, arriving in pieces
        first.sendall(b"y" * 5000 + b"\n$OK*00\n")
        assert _until(lambda: len(got) == 2)
        assert len(got[0]) == MAX_LINE + 1 and got[1] == b"$OK*00"  # the rest skipped
        for _ in range(MAX_CLIENTS + 3):
            clients.append(socket.create_connection(("127.0.0.1", port)))
        assert _until(lambda: inputs.counts.refused >= 3)
        assert inputs.counts.connections == MAX_CLIENTS
    finally:
        for c in clients:
            c.close()
        inputs.close()


def test_tcp_client_reconnects_and_outputs_never_block(tmp_path: Path) -> None:
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]
    got: list[bytes] = []
    inputs = LineInputs([f"tcp://127.0.0.1:{port}"], lambda line, wall: got.append(line),
                        max_line_rate=100)
    inputs.start()
    try:
        conn, _ = server.accept()
        conn.sendall(b"$ONE*00\n")
        assert _until(lambda: got == [b"$ONE*00"])
        conn.close()
        conn, _ = server.accept()  # it comes back
        conn.sendall(b"$TWO*00\n")
        assert _until(lambda: got[-1:] == [b"$TWO*00"])
        conn.close()
    finally:
        inputs.close()
        server.close()
    out_port = _port(socket.SOCK_STREAM)
    outputs = LineOutputs([f"tcp-server://127.0.0.1:{out_port}"])
    try:
        slow = socket.create_connection(("127.0.0.1", out_port))
        slow.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        start = time.monotonic()
        for _ in range(2000):  # a client that never reads
            outputs.send(["$PVMC,STA," + "9" * 60 + "*00"] * 100)
        assert time.monotonic() - start < 30.0
        assert outputs.lost > 0
        slow.close()
    finally:
        outputs.close()
    log = SentenceLog(tmp_path / "nmea.log")
    log.write("<", [b"$IN*00\r\n", b"\xff"], time.monotonic())
    log.write(">", ["$OUT*00"], time.monotonic())
    log.close()
    lines = (tmp_path / "nmea.log").read_text().splitlines()
    assert [ln.split(" ", 1)[1] for ln in lines] == ["< $IN*00", "< \\xff", "> $OUT*00"]
