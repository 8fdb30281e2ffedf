"""Bad input gets one ``error:`` line (file, field as written, problem) and exit 2.

Every case here used to end in a traceback, a hang, a silently ignored value or a
mixed results directory. ``--out`` problems must be found before the simulation.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import psutil
import pytest

from cli_checks import error_line
from vesselmpc.cli import main
from vesselmpc.encounters.traffic_situation import read_traffic_situation
from vesselmpc.errors import ConfigError
from vesselmpc.json_output import finite as strict_json_value
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario import toml_writer
from vesselmpc.scenario.budget import ENV_MAX_SAMPLES
from vesselmpc.scenario.loader import apply_override, load_raw, load_scenario
from vesselmpc.sim import runner

VESSELMPC = str(Path(sys.executable).with_name("vesselmpc"))
TRACKING = resolve_scenario("tracking_straight")
DISTURBED = resolve_scenario("tracking_straight_disturbed")

CAMPAIGN = """
[campaign]
name = "inputs"
seed = 1
runs = 2
duration = 160.0

[generator]
tcpa = [70.0, 90.0]
post_cpa = 60.0
"""


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if a simulation starts (input errors must come first)."""
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the simulation started before the input was checked")

    monkeypatch.setattr(runner, "run_scenario", refuse)


# -- scenario and campaign files ----------------------------------------------------------

@pytest.mark.parametrize("command", ["run", "campaign"])
def test_binary_garbage_is_not_utf8(tmp_path: Path, command: str, no_simulation: None,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "garbage.toml"
    file.write_bytes(bytes([0xFF, 0xFE, 0x80, 0x00, 0x9C]) + os.urandom(200))
    assert main([command, str(file)]) == 2
    assert re.fullmatch(rf"error: {re.escape(str(file))}: is not UTF-8 text \(undecodable "
                        r"byte at offset 0\); is it the right file\?", error_line(capsys))


def test_nul_bytes_are_not_a_text_file(tmp_path: Path, no_simulation: None,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "nul.toml"
    file.write_bytes(b"[scenario]\x00\x00")
    assert main(["run", str(file)]) == 2
    assert error_line(capsys) == f"error: {file}: is not a text file (it contains NUL bytes)"


def test_a_utf8_bom_is_accepted(tmp_path: Path) -> None:
    file = tmp_path / "bom.toml"
    file.write_bytes(b"\xef\xbb\xbf" + TRACKING.read_bytes())
    assert load_scenario(file).scenario.name == load_scenario(TRACKING).scenario.name


@pytest.mark.parametrize("command, kind", [("run", "scenario"), ("campaign", "campaign")])
def test_a_directory_is_not_an_input_file(tmp_path: Path, command: str, kind: str,
                                          no_simulation: None,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "folder"
    folder.mkdir()
    assert main([command, str(folder)]) == 2
    assert error_line(capsys).startswith(f"error: {folder}: is a directory, not a {kind} file")


# -- --out, checked before simulating -----------------------------------------------------

def test_out_that_is_a_file(tmp_path: Path, no_simulation: None,
                            capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "taken"
    file.write_text("mine")
    assert main(["run", "tracking_straight", "--out", str(file)]) == 2
    assert error_line(capsys) == f"error: --out: {file} is an existing file, not a directory"
    assert file.read_text() == "mine"


def test_out_below_a_file(tmp_path: Path, no_simulation: None,
                          capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "taken"
    file.write_text("mine")
    assert main(["run", "tracking_straight", "--out", str(file / "sub")]) == 2
    assert error_line(capsys) == f"error: --out: {file / 'sub'} lies below {file}, which is a file"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_out_in_a_read_only_directory(tmp_path: Path, no_simulation: None,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main(["run", "tracking_straight", "--out", str(locked / "res")]) == 2
        assert error_line(capsys).startswith(f"error: --out: cannot write in {locked} (")
    finally:
        locked.chmod(0o755)


def test_out_holding_other_files_is_not_replaced(tmp_path: Path, no_simulation: None,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "chapter1.tex").write_text("precious")
    assert main(["run", "tracking_straight", "--out", str(mine)]) == 2
    assert "already holds files that are not vesselmpc results (chapter1.tex)" in \
        error_line(capsys)
    assert (mine / "chapter1.tex").read_text() == "precious"


@pytest.mark.parametrize("command", ["run", "campaign"])
def test_out_check_in_the_campaign_too(tmp_path: Path, command: str,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "c.toml"
    spec.write_text(CAMPAIGN)
    file = tmp_path / "taken"
    file.write_text("mine")
    source = "tracking_straight" if command == "run" else str(spec)
    assert main([command, source, "--out", str(file)]) == 2
    assert error_line(capsys).startswith(f"error: --out: {file}")


@pytest.mark.slow
def test_reusing_out_replaces_the_previous_results_as_a_whole(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "res"
    assert main(["run", "headon_circle", "--set", "scenario.duration=30", "--out",
                 str(out)]) == 0
    assert (out / "encounter.png").is_file() or any(out.glob("*.png"))
    first = {p.name for p in out.iterdir()}
    (out / "stale.png").write_text("from an older run")
    assert main(["run", "tracking_straight", "--set", "scenario.duration=20", "--out",
                 str(out), "--no-plots"]) == 0
    capsys.readouterr()
    # the solver log is part of every results directory (written even when empty)
    assert sorted(p.name for p in out.iterdir()) == ["record.json", "record.npz",
                                                     "solver.log", "summary.json"]
    assert json.loads((out / "summary.json").read_text())["scenario"] == "tracking_straight"
    assert first - {"record.json", "record.npz", "solver.log", "summary.json"}  # figures
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging left


# -- values that would hang or be silently changed ----------------------------------------

@pytest.mark.parametrize("assignment, field, problem", [
    ("scenario.duration=0.001", None,
     "0.001 s is shorter than one controller step (controller.horizon.sample_time = 5 s), "
     "so nothing would be simulated"),
    ("controller.horizon.sample_time=1e6", "scenario.duration",
     "1000 s is shorter than one controller step (controller.horizon.sample_time = 1e+06 s)"),
    ("scenario.duration=1e9", None,
     "the run would need 1.62e+10 samples (2e+08 controller steps of 5 s, plant step 0.1 s, "
     "over 1e+09 s), more than the limit of 5000000 (VESSELMPC_MAX_SAMPLES)"),
    ("controller.horizon.sample_time=1e-6", None,
     "the run would need 3.2e+10 samples (1e+09 controller steps of 1e-06 s"),
])
def test_run_size_is_checked(assignment: str, field: str | None, problem: str,
                             no_simulation: None, capsys: pytest.CaptureFixture[str]) -> None:
    """An error in the field a ``--set`` gave names the option; in another, the file."""
    start = time.monotonic()
    assert main(["run", "tracking_straight", "--set", assignment]) == 2
    line = error_line(capsys)
    if field is None:
        assert line.startswith(f"error: --set {assignment}: {problem}"), line
        assert "(in " not in line
    else:
        assert line.startswith(f"error: {field}: {problem}"), line
        assert line.endswith(f"(in {TRACKING})")
    assert time.monotonic() - start < 60.0  # a safety net: nothing was allocated or run


def test_the_sample_limit_is_configurable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(ENV_MAX_SAMPLES, "1000")
    with pytest.raises(ConfigError) as err:
        load_scenario(TRACKING)
    assert "more than the limit of 1000 (VESSELMPC_MAX_SAMPLES)" in err.value.problem
    monkeypatch.setenv(ENV_MAX_SAMPLES, "lots")
    with pytest.raises(ConfigError) as err:
        load_scenario(TRACKING)
    assert err.value.field == ENV_MAX_SAMPLES


@pytest.mark.parametrize("assignment, expected", [
    ("controller.observer.gain=[-1, 1, 1]",
     "error: controller.observer.gain: must be positive definite, got eigenvalues "
     "[-1.0, 1.0, 1.0]"),
    ("controller.observer.gain=[1000, 1000, 1000]",
     "error: controller.observer.gain: a gain of 1000 1/s makes the continuous observer's "
     "integration (RK4, steps of 0.1 s) unstable; use gains below 27.85 1/s"),
    ("controller.limits.tau_u_min=1e9",
     "error: controller.limits.tau_u_min: 1e+09 must be below controller.limits.tau_u_max "
     "(240000; the vessel's value when not set)"),
])
def test_messages_name_the_scenario_field_and_the_file(
        assignment: str, expected: str, no_simulation: None, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    """The same value in the file names the field and the file; given with ``--set``,
    the option."""
    data = load_raw(DISTURBED)
    apply_override(data, assignment)
    path = tmp_path / "s.toml"
    path.write_text(toml_writer.dumps(data))
    assert main(["run", str(path)]) == 2
    assert error_line(capsys) == f"{expected} (in {path})"
    assert main(["run", "tracking_straight_disturbed", "--set", assignment]) == 2
    field = expected.removeprefix("error: ").split(": ", 1)[0]
    assert error_line(capsys) == expected.replace(f"error: {field}:",
                                                  f"error: --set {assignment}:")


@pytest.mark.parametrize("scenario, assignment, expected", [
    ("tracking_straight", "controller.horizn=20", "error: --set controller.horizn=20: unknown "
     "key controller.horizn (not part of the scenario schema; did you mean horizon?)"),
    ("headon_circle", "reference.initial.surge=12", "error: --set reference.initial.surge=12: "
     "12 m/s is above the top speed of abdelaal2018 (11.2 m/s); speeds are in m/s (12 kn "
     "would be 6.17 m/s)"),
])
def test_a_set_error_is_one_line_naming_the_option(
        scenario: str, assignment: str, expected: str, no_simulation: None,
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", scenario, "--set", assignment, "--no-plots"]) == 2
    assert error_line(capsys) == expected


def test_a_set_typo_from_the_command_line_exits_2_with_one_error_line() -> None:
    proc = subprocess.run([VESSELMPC, "run", "tracking_straight", "--set",
                           "controller.horizn=20", "--no-plots"], check=False,
                          capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "error: --set controller.horizn=20: unknown key controller.horizn (not part of the "
        "scenario schema; did you mean horizon?)"]


def test_a_zero_hard_penalty_is_an_error_line(no_simulation: None,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """``collision.hard_penalty`` has one bound (> 0) for files and code alike."""
    assert main(["run", "headon_circle", "--set", "collision.hard_penalty=0"]) == 2
    assert error_line(capsys) == ("error: --set collision.hard_penalty=0: Input should be "
                                  "greater than 0")


def test_json_output_never_holds_infinity() -> None:
    value = strict_json_value({"a": float("inf"), "b": [1.0, float("nan")], "c": {"d": 2}})
    assert value == {"a": None, "b": [1.0, None], "c": {"d": 2}}
    json.dumps(value, allow_nan=False)


# -- campaigns ----------------------------------------------------------------------------

@pytest.mark.parametrize("replace, expected", [
    ("runs = 2", "error: campaign.runs: 1000000 runs is more than the limit of 100000 per "
                 "campaign; split the study into several campaigns (other seeds)"),
    ("duration = 160.0", "error: campaign.duration: 1e+09 s is more than the limit of "
                         "86400 s (one day) per run"),
])
def test_absurd_campaign_sizes_are_refused(tmp_path: Path, replace: str, expected: str,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "big.toml"
    big = "runs = 1000000" if replace.startswith("runs") else "duration = 1e9"
    spec.write_text(CAMPAIGN.replace(replace, big))
    assert main(["campaign", str(spec), "--out", str(tmp_path / "o")]) == 2
    assert error_line(capsys) == f"{expected} (in {spec})"
    assert not (tmp_path / "o").exists()


def test_a_partial_encounter_table_keeps_the_other_defaults(tmp_path: Path) -> None:
    from vesselmpc.campaign.config import load_campaign_spec

    spec = tmp_path / "partial.toml"
    spec.write_text(CAMPAIGN + "\n[generator.head_on]\nspeed_ratio = [0.8, 1.0]\n")
    head_on = load_campaign_spec(spec).generator.head_on
    assert head_on.speed_ratio == (0.8, 1.0) and head_on.bearing_deg == (-5.0, 5.0)
    spec.write_text(CAMPAIGN + "\n[generator.head_on]\nbering_deg = [0.8, 1.0]\n")
    with pytest.raises(ConfigError) as err:
        load_campaign_spec(spec)
    assert err.value.field == "generator.head_on.bering_deg"


def test_an_unreachable_dask_scheduler_is_one_error_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "c.toml"
    spec.write_text(CAMPAIGN)
    out = tmp_path / "o"
    start = time.monotonic()
    assert main(["campaign", str(spec), "--dask", "tcp://127.0.0.1:1", "--out", str(out)]) == 2
    assert time.monotonic() - start < 60.0  # a safety net: no waiting for a connection
    assert error_line(capsys) == ("error: --dask: no Dask scheduler reachable at "
                                  "tcp://127.0.0.1:1 (Connection refused); start one or use "
                                  "--dask local")
    assert not out.exists()


# -- report -------------------------------------------------------------------------------

def test_report_on_a_corrupt_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text('{"scenario": "x", ')
    assert main(["report", str(run), "--out", str(tmp_path / "r.html")]) == 2
    assert error_line(capsys).startswith(f"error: {run / 'summary.json'}: not a readable "
                                         "JSON file (JSONDecodeError: ")
    assert not (tmp_path / "r.html").exists()


# -- traffic situations -------------------------------------------------------------------

def _situation(tmp_path: Path, own: dict[str, float],
               target: dict[str, float] | None = None) -> Path:
    def ship(p: dict[str, float]) -> dict[str, Any]:
        return {"initial": {"position": {"lat": p["lat"], "lon": p["lon"]},
                            "sog": p.get("sog", 10.0), "cog": 0.0}}

    doc = {"ownShip": ship(own), "targetShips": [ship(target)] if target else []}
    file = tmp_path / "ts.json"
    file.write_text(json.dumps(doc))
    return file


@pytest.mark.parametrize("own, target, field, problem", [
    ({"lat": 10.0, "lon": 5.0}, {"lat": -90.0, "lon": 5.0}, "targetShips.0.initial.position",
     "lat -90, lon 5 deg lies 11108 km from the own ship"),
    ({"lat": 10.0, "lon": 5.0}, {"lat": 10.0, "lon": -175.0}, "targetShips.0.initial.position",
     "lat 10, lon -175 deg lies 17792 km from the own ship"),
    ({"lat": 10.0, "lon": 5.0}, {"lat": 10.01, "lon": 5.0, "sog": 1e6},
     "targetShips.0.initial.sog", "1e+06 kn is faster than any ship (at most 100 kn)"),
    ({"lat": 89.5, "lon": 5.0}, None, "ownShip.initial.position.lat",
     "89.5 deg is too close to a pole for the local flat-earth frame"),
])
def test_traffic_situations_out_of_range(tmp_path: Path, own: dict[str, float],
                                         target: dict[str, float] | None, field: str,
                                         problem: str) -> None:
    file = _situation(tmp_path, own, target)
    with pytest.raises(ConfigError) as err:
        read_traffic_situation(file)
    assert err.value.field == field
    assert err.value.problem.startswith(problem), err.value.problem
    assert err.value.problem.endswith(f"(in {file})")


# -- Ctrl-C at random times (subprocess) --------------------------------------------------
# The signal goes to the command's whole process group, as Ctrl-C in a terminal sends it
# (the compiler of a solver build gets it too). Outcomes are asserted, never latencies:
# the time limits are safety nets against a hang, far above any run's length.

HANG = 300.0  # s, a command that has not ended by then hangs


def _run_command(out: Path, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    """``vesselmpc run headon_circle`` into ``out``, leading a session of its own."""
    return subprocess.Popen([VESSELMPC, "run", "headon_circle", "--set",
                             "scenario.duration=120", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=True)


def _session(sid: int) -> list[psutil.Process]:
    """The live processes of session ``sid``: the command and all it started."""
    found = []
    for proc in psutil.process_iter():
        try:
            if os.getsid(proc.pid) == sid and proc.status() != psutil.STATUS_ZOMBIE:
                found.append(proc)
        except (OSError, psutil.Error):
            continue
    return found


def _wait_for(condition: Callable[[], Any], what: str, timeout: float = HANG) -> Any:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if value := condition():
            return value
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


def _maps(pid: int, library: str) -> bool:
    """Process ``pid`` has loaded a shared library whose path holds ``library``."""
    try:
        return any(library in m.path for m in psutil.Process(pid).memory_maps())
    except psutil.Error:
        return False


def _importing(proc: subprocess.Popen[str]) -> bool:
    """The command has begun importing its modules (numpy is loaded), or has ended."""
    return proc.poll() is not None or _maps(proc.pid, "_multiarray_umath")


def _interrupt(proc: subprocess.Popen[str]) -> str:
    """Ctrl-C to the command's process group; its stderr once it has ended."""
    with contextlib.suppress(ProcessLookupError):  # it may have ended already
        os.killpg(proc.pid, signal.SIGINT)
    try:
        _, stderr = proc.communicate(timeout=HANG)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    return stderr


def _assert_interrupted(proc: subprocess.Popen[str], stderr: str, out: Path) -> None:
    assert proc.returncode == 130, (proc.returncode, stderr)
    assert stderr.strip().endswith("interrupted"), stderr
    assert not out.exists()  # nothing half-written
    assert not [p.name for p in out.parent.iterdir() if p.name.startswith(".")]  # no staging
    # the command's children (a compiler, a worker) go with it: no orphan
    _wait_for(lambda: not _session(proc.pid), "the command's processes to end")


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One uninterrupted run: its results, and its solver built into the cache."""
    out = tmp_path_factory.mktemp("finished") / "res"
    proc = _run_command(out)
    _, stderr = proc.communicate(timeout=HANG)
    assert proc.returncode == 0, stderr
    return out


@pytest.mark.slow
def test_ctrl_c_at_any_time_exits_130_at_once_and_leaves_nothing(
        tmp_path: Path, finished_run: Path) -> None:
    """At once: the handler exits without unwinding (no ``KeyboardInterrupt`` raised
    into compiled code, so no traceback, no ``SystemError``); the signal's time is not
    measured (a loaded machine delays it)."""
    with np.load(finished_run / "record.npz") as record:
        arrays = {name: record[name].shape for name in record.files}
    rng = random.Random(11)
    # counted from the start of the command's imports (its handler is set by then), the
    # interrupts land in the imports, the solver load, the loop, plotting and saving; the
    # last delays fall after the end (exit 0 then, results whole)
    delays = [rng.uniform(0.0, 4.5) for _ in range(8)]
    for i, delay in enumerate(delays):
        out = tmp_path / f"res{i}"
        proc = _run_command(out)
        _wait_for(functools.partial(_importing, proc), "the command's imports")
        time.sleep(delay)
        stderr = _interrupt(proc)
        assert "Traceback" not in stderr and "SystemError" not in stderr, stderr
        if proc.returncode == 0:  # finished before the signal: the results are whole
            assert "interrupted" not in stderr
            with np.load(out / "record.npz") as record:
                assert {name: record[name].shape for name in record.files} == arrays
            summary = json.loads((out / "summary.json").read_text())
            assert summary["scenario"] == "headon_circle"
            assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
            continue
        _assert_interrupted(proc, stderr, out)


@pytest.mark.slow
@pytest.mark.acados
@pytest.mark.parametrize("stage", ["render", "compile"])
def test_ctrl_c_in_a_solver_build_stops_the_compiler_and_the_next_run_builds(
        tmp_path: Path, stage: str) -> None:
    """Interrupted while acados renders the solver's code or its compiler runs (an
    empty solver cache), the command exits 130 and takes its children with it (acados
    renders with ``os.system``, which hid the interrupt: exit 2, "build failed"); the
    half-built solver does not stop the next run, which builds it again and finishes."""
    env = {**os.environ, "VESSELMPC_CACHE": str(tmp_path / "cache")}
    out = tmp_path / "res"
    proc = _run_command(out, env)
    names = {"render": ("t_renderer",), "compile": ("cc1", "cc", "gcc", "make")}[stage]

    def building() -> bool:
        return proc.poll() is not None or any(p.name() in names for p in _session(proc.pid))

    _wait_for(building, f"the solver build ({stage})")
    stderr = _interrupt(proc)
    assert "Traceback" not in stderr, stderr
    _assert_interrupted(proc, stderr, out)
    again = _run_command(out, env)
    _, stderr = again.communicate(timeout=HANG)
    assert again.returncode == 0, stderr
    assert (out / "record.npz").is_file()
