"""The animation: a GIF with the requested frames; MP4 through ffmpeg when present."""

from __future__ import annotations

import stat
from pathlib import Path

import numpy as np
import pytest
from matplotlib.text import Text
from PIL import Image
from viz_records import DT, build_record

from vesselmpc.errors import ConfigError, MissingToolError
from vesselmpc.evaluation.tracking import position_errors
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import animation
from vesselmpc.viz import geometry as geo


def test_gif_has_the_frames(head_on: SimulationRecord, tmp_path: Path,
                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    gif = animation.animate(head_on, tmp_path / "a.gif", fps=8, max_frames=12,
                            mp4_beside=True)
    assert gif == tmp_path / "a.gif" and gif.stat().st_size > 10_000
    with Image.open(gif) as im:
        assert im.n_frames == 12
        assert im.width > 800
    assert not gif.with_suffix(".mp4").exists()


def test_mp4_without_ffmpeg_is_an_error_not_a_gif(tracking: SimulationRecord, tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    with pytest.raises(MissingToolError, match="ffmpeg"):
        animation.animate(tracking, tmp_path / "x.mp4", max_frames=3)
    with pytest.raises(ConfigError, match=r"\.gif or \.mp4"):
        animation.animate(tracking, tmp_path / "x.png", max_frames=3)
    assert list(tmp_path.iterdir()) == []


def _on_reference_record() -> SimulationRecord:
    """Own ship exactly on a reference that moves north at 5 m/s: the record's error is 0."""
    fine_t = np.arange(0.0, 300.0 + 1e-9, DT)
    n = len(fine_t)
    fine_x = np.column_stack([5.0 * fine_t, np.zeros(n), np.zeros(n), np.full(n, 5.0),
                              np.zeros(n), np.zeros(n)])
    return build_record("on_reference", fine_x, fine_t, [], None,
                        None, None)


def _shown_error(record: SimulationRecord, k: int) -> float:
    """The position error written in the animation's frame at fine sample ``k``."""
    _fig, moving, update = animation._scene(record)
    update(k)
    texts = [a.get_text() for a in moving if isinstance(a, Text)]
    shown = [t for t in texts if t.startswith("position error")]
    assert len(shown) == 1, texts
    return float(shown[0].split()[2])


def test_animation_error_is_the_record_error_at_the_frame_times() -> None:
    record = _on_reference_record()
    assert np.all(position_errors(record) < 1e-9)
    frames = animation.frame_indices(record, 80)
    between = [int(k) for k in frames if record.fine_t[k] % record.sample_time > 0.0]
    assert between  # frames between the control steps: there the old code was off
    errors = [animation.position_error(record, int(k)) for k in frames]
    # holding the reference over a step would show up to 5 m/s x 4.5 s = 22.5 m
    assert max(errors) < 1e-9
    assert _shown_error(record, between[-1]) == 0.0


def test_animation_error_equals_the_record_error_at_control_steps(
        tracking: SimulationRecord) -> None:
    record_errors = position_errors(tracking)
    every = round(tracking.sample_time / DT)
    for step in range(0, len(tracking.t), 7):
        k = step * every
        assert tracking.fine_t[k] == tracking.t[step]
        assert animation.position_error(tracking, k) == pytest.approx(record_errors[step],
                                                                      abs=1e-9)
    k = 14 * every
    assert _shown_error(tracking, k) == pytest.approx(record_errors[14], abs=0.051)


def test_reference_between_steps_is_interpolated(tracking: SimulationRecord) -> None:
    t = np.array([tracking.t[3], 0.5 * (tracking.t[3] + tracking.t[4]), tracking.t[-1] + 2.0])
    ref = geo.reference_at(tracking, t)
    np.testing.assert_allclose(ref[0], tracking.x_ref[3, :3])
    np.testing.assert_allclose(ref[1], 0.5 * (tracking.x_ref[3, :3] + tracking.x_ref[4, :3]))
    assert ref[2, 0] == pytest.approx(tracking.x_ref[-1, 0] + 5.0 * 2.0)  # 5 m/s onwards


def test_frames_change_over_time(crossing_ellipse: SimulationRecord) -> None:
    frames = animation.render_frames(crossing_ellipse, max_frames=3)
    assert len(frames) == 3
    assert (frames[0] != frames[-1]).any()


def test_mp4_is_piped_to_ffmpeg_when_found(tracking: SimulationRecord, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    fake = tmp_path / "ffmpeg"
    fake.write_text('#!/bin/sh\ncat > "$(dirname "$0")/stdin.raw"\n'
                    'for last; do :; done\necho fake > "$last"\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr(animation.shutil, "which", lambda name: str(fake))
    gif = animation.animate(tracking, tmp_path / "run.gif", max_frames=4, mp4_beside=True)
    assert gif.with_suffix(".mp4").read_text().strip() == "fake"
    with Image.open(gif) as im:
        w, h = im.size
        assert im.n_frames == 4
    assert (tmp_path / "stdin.raw").stat().st_size == 4 * h * w * 3


def test_mp4_asked_for_is_written_alone(tracking: SimulationRecord, tmp_path: Path,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    fake = tmp_path / "ffmpeg"
    fake.write_text('#!/bin/sh\ncat > /dev/null\nfor last; do :; done\necho fake > "$last"\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr(animation.shutil, "which", lambda name: str(fake))
    out = animation.animate(tracking, tmp_path / "clip.mp4", max_frames=3)
    assert out == tmp_path / "clip.mp4" and out.read_text().strip() == "fake"
    assert not (tmp_path / "clip.gif").exists()
