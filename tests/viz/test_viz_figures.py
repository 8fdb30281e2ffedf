"""The standard figures: written, non-empty, about 1000 px wide, NED plan view."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.text import Text
from PIL import Image
from viz_records import DT, LABELS, _own_path, _target, build_record

from vesselmpc.colav.domains import Domain
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import animation, plot_record
from vesselmpc.viz.figures import FIGURES
from vesselmpc.viz.labels import run_title
from vesselmpc.viz.trajectory import encounter_figure, trajectory_figure

TARGET_FIGURES = {"encounter.png", "distances.png"}


def _check_pngs(paths: list[Path]) -> None:
    for path in paths:
        assert path.is_file() and path.stat().st_size > 10_000, path
        with Image.open(path) as im:
            assert im.format == "PNG"
            assert 900 <= im.width <= 1100, (path.name, im.size)


def test_tracking_record_gets_every_figure_but_the_target_ones(
        tracking: SimulationRecord, tmp_path: Path) -> None:
    paths = plot_record(tracking, tmp_path / "out")
    assert {p.name for p in paths} == set(FIGURES) - TARGET_FIGURES
    _check_pngs(paths)


@pytest.mark.parametrize("name", ["head_on", "crossing_ellipse"])
def test_collision_records_get_all_figures(name: str, request: pytest.FixtureRequest,
                                           tmp_path: Path) -> None:
    record: SimulationRecord = request.getfixturevalue(name)
    paths = plot_record(record, tmp_path)
    assert [p.name for p in paths] == list(FIGURES)
    _check_pngs(paths)


def test_trajectory_axes_are_east_horizontal_north_vertical_equal(
        head_on: SimulationRecord) -> None:
    fig = trajectory_figure(head_on)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "east [m]"
    assert ax.get_ylabel() == "north [m]"
    assert ax.get_aspect() == 1.0
    own = next(line for line in ax.get_lines() if len(line.get_xdata()) == len(head_on.fine_t))
    np.testing.assert_allclose(own.get_xdata(), head_on.fine_x[:, 1])
    np.testing.assert_allclose(own.get_ydata(), head_on.fine_x[:, 0])
    # The target comes from the north: its track is on the vertical axis, high up.
    tgt = head_on.targets_fine[0]
    assert ax.get_ylim()[1] >= tgt[:, 0].max()
    assert ax.get_title()
    assert fig.legends, "legend outside the axes (does not cover the tracks)"
    assert not ax.get_legend()


def test_tracking_trajectory_has_a_zoom_on_the_transient(tracking: SimulationRecord) -> None:
    fig = trajectory_figure(tracking)
    assert len(fig.axes) == 2
    for ax in fig.axes:
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("east [m]", "north [m]")
        assert ax.get_aspect() == 1.0


def test_encounter_panels_show_each_cpa_at_true_size(crossing_ellipse: SimulationRecord) -> None:
    fig = encounter_figure(crossing_ellipse)
    assert fig is not None
    panels = [ax for ax in fig.axes if ax.get_xlabel() == "east [m]"]
    assert len(panels) == 2
    dist = np.hypot(*(crossing_ellipse.fine_x[None, :, :2]
                      - crossing_ellipse.targets_fine[:, :, :2]).transpose(2, 0, 1))
    for ax, d in zip(panels, dist, strict=True):
        k = int(np.argmin(d))
        east, north = crossing_ellipse.fine_x[k, 1], crossing_ellipse.fine_x[k, 0]
        assert ax.get_xlim()[0] < east < ax.get_xlim()[1]
        assert ax.get_ylim()[0] < north < ax.get_ylim()[1]
        assert ax.get_aspect() == 1.0
        assert f"{d[k]:.1f} m" in ax.get_title()


def test_no_target_figures_without_targets(tracking: SimulationRecord) -> None:
    assert encounter_figure(tracking) is None


def test_reference_is_drawn_above_the_tracks(head_on: SimulationRecord) -> None:
    # head-on: the target may sail right along the reference; the reference stays visible
    ax = trajectory_figure(head_on).axes[0]
    ref = next(line for line in ax.get_lines() if line.get_gid() == "reference")
    tracks = [line for line in ax.get_lines() if str(line.get_gid()).startswith("track")]
    assert {line.get_gid() for line in tracks} == {"track own", "track T1"}
    assert all(ref.get_zorder() > line.get_zorder() for line in tracks)
    assert ref.get_linestyle() not in ("-", "solid")  # dashed: the track shows through
    # the animation blits its artists in list order: the reference comes after the tracks
    _fig, moving, _update = animation._scene(head_on)
    gids = [str(a.get_gid()) for a in moving]
    refs = [i for i, g in enumerate(gids) if g == "reference"]
    tracks = [i for i, g in enumerate(gids) if g.startswith("track")]
    assert len(refs) == 2 and len(tracks) == 4  # two panels
    assert min(refs) > max(tracks)


def _with_observer(record: SimulationRecord, enabled: bool) -> SimulationRecord:
    from dataclasses import replace

    return replace(record, scenario={**record.scenario,
                                     "controller": {"observer": {"enabled": enabled}}})


def test_runs_with_and_without_observer_get_different_titles(
        tracking: SimulationRecord) -> None:
    ndo, nmpc = _with_observer(tracking, True), _with_observer(tracking, False)
    assert run_title(ndo) == "synthetic_tracking (NMPC-NDO)"
    assert run_title(nmpc) == "synthetic_tracking (NMPC)"
    titles = [trajectory_figure(r).get_suptitle() for r in (ndo, nmpc)]
    assert titles[0] != titles[1] and "NMPC-NDO" in titles[0]
    assert animation._stamp(ndo, 0) != animation._stamp(nmpc, 0)


def _two_close_cpas() -> SimulationRecord:
    """Two head-on targets 100 m apart abeam: their CPAs are at nearly one place."""
    fine_t = np.arange(0.0, 600.0 + 1e-9, DT)
    own = _own_path(fine_t, 85.0, 300.0, 110.0)
    targets = [("T1", _target(fine_t, 3000.0, -20.0, np.pi, 5.0)),
               ("T2", _target(fine_t, 3000.0, -120.0, np.pi, 5.0))]
    k = len(np.arange(0, len(fine_t) - 1, 10))
    rad = Domain.circle(40.0)
    return build_record("two_close_cpas", own, fine_t, targets, "circle", rad, rad,
                        np.full((k, 2), LABELS.index("head_on"), dtype=np.int64))


def test_cpa_labels_do_not_overlap() -> None:
    fig = trajectory_figure(_two_close_cpas())
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    ax = fig.axes[0]
    cpa = [t for t in ax.texts if str(t.get_gid()).startswith("cpa")]
    assert len(cpa) == 2
    boxes = [Text.get_window_extent(t, renderer) for t in cpa]
    assert not boxes[0].overlaps(boxes[1])
    frame = ax.get_window_extent(renderer)
    others = [Text.get_window_extent(t, renderer) for t in ax.texts
              if t not in cpa and t.get_text()]
    for box in boxes:
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1
        assert frame.y0 <= box.y0 and box.y1 <= frame.y1
        assert not any(box.overlaps(o) for o in others)


def test_heading_panel_shades_the_alteration_and_return_episodes(
        head_on: SimulationRecord) -> None:
    import matplotlib.pyplot as plt

    from vesselmpc.evaluation.encounter import encounter_metrics
    from vesselmpc.viz.timeseries import EPISODE_COLOURS, _mark_episodes

    expected = encounter_metrics(head_on)["alteration_episodes"]
    assert [e["kind"] for e in expected] == ["alteration", "return"]
    fig, ax = plt.subplots()
    try:
        assert _mark_episodes(ax, head_on, -180.0)
        spans = [p for p in ax.patches if p.get_facecolor()[:3] != (1.0, 1.0, 1.0)]
        assert len(spans) == len(expected)
        for patch, ep in zip(spans, expected, strict=True):
            x0, x1 = patch.get_path().get_extents(patch.get_transform()).intervalx
            data = ax.transData.inverted().transform([[x0, 0.0], [x1, 0.0]])[:, 0]
            assert data == pytest.approx([ep["start_s"], ep["end_s"]], abs=1.0)
            assert patch.get_facecolor()[:3] == pytest.approx(
                tuple(int(EPISODE_COLOURS[ep["kind"]][i:i + 2], 16) / 255 for i in (1, 3, 5)))
        assert any("stbd" in t.get_text() for t in ax.texts)
    finally:
        plt.close(fig)
