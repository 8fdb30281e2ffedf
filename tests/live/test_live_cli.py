"""``vesselmpc live`` refuses bad settings with one ``error:`` line, before any build."""

from __future__ import annotations

import socket

import pytest
from tests.cli_checks import error_line

from vesselmpc.cli import main


def test_a_bad_endpoint_names_the_option(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["live", "multi_target", "--set", 'live.inputs=["udpx://host:1"]']) == 2
    line = error_line(capsys)
    assert "--set live.inputs" in line and "udp://HOST:PORT" in line


def test_a_port_in_use_names_the_endpoint(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        assert main(["live", "multi_target", "--out", "run", "--set",
                     f'live.inputs=["tcp-server://127.0.0.1:{port}"]']) == 2
    line = error_line(capsys)
    assert f"tcp-server://127.0.0.1:{port}" in line and "cannot open" in line


def test_bad_times(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["live", "multi_target", "--time-factor", "0"]) == 2
    assert "--time-factor" in error_line(capsys)
    assert main(["live", "multi_target", "--set", "live.dead_reckoning=1",
                 "--set", "live.fix_timeout=5"]) == 2
    assert "dead_reckoning" in error_line(capsys)


def test_sil_refuses_bad_settings_before_starting(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sil", "crossing_ellipse", "--time-factor", "-1", "--json"]) == 2
    assert "--time-factor" in error_line(capsys)
    assert main(["sil", "crossing_ellipse", "--set", "live.deadline=-1", "--json"]) == 2
    assert "--set live.deadline" in error_line(capsys)
