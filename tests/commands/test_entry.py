"""The console script: once the command has returned, a Ctrl-C cannot kill the
finished process while Python shuts down (its finalization restores SIGINT's default
action; a signal there ended a finished run with -2 and no message)."""

from __future__ import annotations

import signal

import pytest

from vesselmpc import cli


def test_the_console_script_ignores_ctrl_c_once_the_command_has_returned(
        monkeypatch: pytest.MonkeyPatch) -> None:
    previous = signal.getsignal(signal.SIGINT)
    seen: list[object] = []

    def command() -> int:
        seen.append(signal.getsignal(signal.SIGINT))
        return 7

    monkeypatch.setattr(cli, "main", command)
    try:
        assert cli.entry() == 7
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
    assert seen == [previous]  # the command itself runs with the handler it was given
