"""Animation of a run: GIF (Pillow) or MP4 (ffmpeg, when it is on the PATH).

Two plan views in NED (east right, north up, equal aspect, m): the whole scene, and
the surroundings of own ship at true size in coordinates relative to own ship (so
the axes stay fixed). Each frame shows the time, the ship outlines, the domains,
the track so far and the NMPC's predicted horizon of the current control step.

Speed: the static parts (axes, ticks, legend, full tracks) are drawn once; each
frame restores that background and draws only the moving artists (blitting), and
the frame buffers go straight to Pillow (GIF) or to an ffmpeg pipe (MP4).
matplotlib's ``PillowWriter``/``FFMpegWriter`` are not used because they redraw
the whole figure for every frame (several times slower). Frames are subsampled
from the plant's fine grid to at most ``max_frames``.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from numpy.typing import NDArray
from PIL import Image

from vesselmpc.errors import ConfigError, MissingToolError
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import geometry as geo
from vesselmpc.viz import style
from vesselmpc.viz.labels import run_title
from vesselmpc.viz.record_chart import draw_record_chart

Frame = NDArray[np.uint8]
Update = Callable[[int], None]
FRAME_DPI = 90
"""Resolution of the frames: the 9.6 in wide figure gives 864 px."""


def frame_indices(record: SimulationRecord, max_frames: int) -> NDArray[np.int64]:
    """Fine-grid indices of the frames: evenly spaced, first and last included."""
    n = len(record.fine_t)
    count = max(2, min(int(max_frames), n))
    return np.unique(np.linspace(0, n - 1, count).round().astype(np.int64))


def _domain_sizes(record: SimulationRecord) -> list[float]:
    doms = [geo.own_domain(record)] + [geo.target_domain(record, i)
                                       for i in range(len(record.targets))]
    return [d.semi_major for d in doms if d is not None]


def _zoom_half_width(record: SimulationRecord) -> float:
    """Half width (m) of the view around own ship."""
    length, _ = geo.own_dimensions(record)
    return max(2.6 * max(_domain_sizes(record), default=0.0), 6.0 * length)


class _Panel:
    """The moving artists of one plan view.

    ``relative``: positions are drawn relative to own ship (the view around it).
    """

    def __init__(self, ax: Axes, record: SimulationRecord, scale: float, relative: bool):
        self.ax, self.record, self.scale, self.relative = ax, record, scale, relative
        self.moving: list[Artist] = []
        fx = np.asarray(record.fine_x)
        xr = np.asarray(record.x_ref)
        self.ref_line = self.faint_own = None
        if xr.size:
            (self.ref_line,) = ax.plot(xr[:, 1], xr[:, 0], label="reference",
                                       **style.REFERENCE_LINE)
        (self.faint_own,) = ax.plot(fx[:, 1], fx[:, 0], color=style.OWN, lw=0.8, alpha=0.3)
        self.faint_targets: list[Line2D] = []
        for i in range(len(record.targets)):
            tf = np.asarray(record.targets_fine[i])
            (line,) = ax.plot(tf[:, 1], tf[:, 0], color=style.target_colour(i), lw=0.8,
                              alpha=0.3)
            self.faint_targets.append(line)
        if self.ref_line is not None:  # drawn per frame, above the tracks (see _scene)
            self.ref_line.set_gid("reference")
            self.moving.append(self.ref_line)
        if relative:  # background tracks move with own ship
            self.moving += [a for a in (self.faint_own,) if a is not None]
            self.moving += self.faint_targets
        (self.track,) = ax.plot([], [], color=style.OWN, lw=1.6, label="own ship",
                                zorder=style.TRACK_Z, gid="track own")
        (self.pred,) = ax.plot([], [], ls=":", marker=".", ms=3, color=style.PREDICTION,
                               lw=1.2, label="predicted horizon", zorder=style.TRACK_Z + 0.3)
        self.moving += [self.track, self.pred]
        self.own_dom_axes = geo.own_domain(record)
        self.own_dom = self._patch(style.OWN, fill=False)
        self.own_hull = self._hull(style.OWN)
        self.ref_hull = None
        if not record.targets and xr.size:
            self.ref_hull = self._add(Polygon(np.zeros((2, 2)), closed=True, fc="none",
                                              ec=style.REFERENCE, lw=0.9, zorder=4.8))
        self.tracks: list[Line2D] = []
        self.hulls: list[Polygon] = []
        self.domains: list[tuple[Polygon, geo.DomainAxes | None]] = []
        for i, info in enumerate(record.targets):
            colour = style.target_colour(i)
            (line,) = ax.plot([], [], color=colour, lw=1.4, label=f"target {info.id}",
                              zorder=style.TRACK_Z, gid=f"track {info.id}")
            self.moving.append(line)
            self.tracks.append(line)
            self.domains.append((self._patch(colour, fill=True), geo.target_domain(record, i)))
            self.hulls.append(self._hull(colour))
        ax.set_xlabel("east relative to own ship [m]" if relative else "east [m]")
        ax.set_ylabel("north relative to own ship [m]" if relative else "north [m]")
        ax.set_aspect("equal", adjustable="box" if relative else "datalim")

    def _add(self, patch: Polygon) -> Polygon:
        self.ax.add_patch(patch)
        self.moving.append(patch)
        return patch

    def _patch(self, colour: str, fill: bool) -> Polygon:
        return self._add(Polygon(np.zeros((2, 2)), closed=True, fc=colour if fill else "none",
                                 ec=colour, lw=1.0, alpha=0.3 if fill else 0.9, zorder=3))

    def _hull(self, colour: str) -> Polygon:
        return self._add(Polygon(np.zeros((2, 2)), closed=True, fc=colour, ec="black", lw=0.6,
                                 zorder=5))

    def update(self, k: int) -> None:
        """Move every artist to fine sample ``k``."""
        rec = self.record
        fx = np.asarray(rec.fine_x)
        x = fx[k]
        off = np.array([x[1], x[0]]) if self.relative else np.zeros(2)
        length, beam = geo.own_dimensions(rec)
        if self.relative:
            xr_all = np.asarray(rec.x_ref)
            if self.ref_line is not None:
                self.ref_line.set_data(xr_all[:, 1] - off[0], xr_all[:, 0] - off[1])
            if self.faint_own is not None:
                self.faint_own.set_data(fx[:, 1] - off[0], fx[:, 0] - off[1])
            for i, line in enumerate(self.faint_targets):
                tf = np.asarray(rec.targets_fine[i])
                line.set_data(tf[:, 1] - off[0], tf[:, 0] - off[1])
        self.track.set_data(fx[: k + 1, 1] - off[0], fx[: k + 1, 0] - off[1])
        self.own_hull.set_xy(geo.hull_outline(x[0], x[1], x[2], length, beam, self.scale) - off)
        if self.own_dom_axes is not None:
            self.own_dom.set_xy(self.own_dom_axes.outline(x[0], x[1], x[2]) - off)
        step = geo.step_at(rec, float(rec.fine_t[k]))
        px = np.asarray(rec.predicted_x)
        if px.ndim == 3 and px.shape[0]:
            self.pred.set_data(px[step, :, 1] - off[0], px[step, :, 0] - off[1])
        if self.ref_hull is not None:
            xr = geo.reference_at(rec, rec.fine_t[k])[0]
            self.ref_hull.set_xy(geo.hull_outline(xr[0], xr[1], xr[2], length, beam,
                                                  self.scale) - off)
        for i, info in enumerate(rec.targets):
            row = np.asarray(rec.targets_fine[i])
            self.tracks[i].set_data(row[: k + 1, 1] - off[0], row[: k + 1, 0] - off[1])
            self.hulls[i].set_xy(geo.hull_outline(row[k, 0], row[k, 1], row[k, 4], info.length,
                                                  info.beam, self.scale) - off)
            patch, dom = self.domains[i]
            if dom is not None:
                patch.set_xy(dom.outline(row[k, 0], row[k, 1], row[k, 4]) - off)


def _scene(record: SimulationRecord) -> tuple[Figure, list[Artist], Update]:
    """The figure, its moving artists and a function that moves them to sample ``k``."""
    fig = style.new_figure(5.0, width=9.6)
    overview, zoom = fig.subplots(1, 2)
    length, _ = geo.own_dimensions(record)
    allpts = np.concatenate([np.asarray(record.fine_x)[:, :2]]
                            + [np.asarray(tf)[:, :2] for tf in record.targets_fine])
    extent = float(max(np.ptp(allpts[:, 0]), np.ptp(allpts[:, 1]), 1.0))
    sizes = _domain_sizes(record)
    scale = geo.hull_scale(extent, length, fraction=0.03,
                           cap=2.0 * min(sizes) / length if sizes else None)
    half = _zoom_half_width(record)
    draw_record_chart(overview, record.scenario, allpts)
    panels = [_Panel(overview, record, scale, relative=False),
              _Panel(zoom, record, 1.0, relative=True)]
    overview.margins(0.05)
    zoom.set_xlim(-half, half)
    zoom.set_ylim(-half, half)
    overview.set_title("scene" + ("" if scale == 1.0 else f" (hulls x{scale:g})"))
    zoom.set_title("around own ship, true size")
    stamp = fig.suptitle(_stamp(record, len(record.fine_t) - 1))
    info = zoom.text(0.02, 0.02, "", transform=zoom.transAxes, fontsize=8, va="bottom",
                     bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.6",
                           "alpha": 0.85}, zorder=8)
    handles, labels = overview.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 5),
               frameon=False)
    # blitting draws in list order: sort by z-order as a full draw would (the reference
    # above the tracks, hulls above domains)
    moving: list[Artist] = sorted([a for p in panels for a in p.moving] + [stamp, info],
                                  key=lambda a: a.get_zorder())
    dist = geo.target_distances(record)

    def update(k: int) -> None:
        for panel in panels:
            panel.update(k)
        stamp.set_text(_stamp(record, k))
        lines = [f"{tgt.id}: {dist[i, k]:.0f} m" for i, tgt in enumerate(record.targets)]
        info.set_text("distance\n" + "\n".join(lines) if lines else
                      f"position error {position_error(record, k):.1f} m")

    update(0)
    fig.canvas.draw()  # lay out once with real content, then freeze the layout
    fig.set_layout_engine("none")
    for artist in moving:
        artist.set_animated(True)
    return fig, moving, update


def _stamp(record: SimulationRecord, k: int) -> str:
    return f"{run_title(record)}    t = {record.fine_t[k]:.0f} s"


def position_error(record: SimulationRecord, k: int) -> float:
    """Distance (m) of own ship at fine sample ``k`` from the reference at that time
    (:func:`~vesselmpc.viz.geometry.reference_at`): the record's position error at the
    control steps."""
    xr = geo.reference_at(record, record.fine_t[k])[0]
    x = np.asarray(record.fine_x)[k]
    return float(np.hypot(x[0] - xr[0], x[1] - xr[1]))


def render_frames(record: SimulationRecord, max_frames: int = 80) -> list[Frame]:
    """RGB frames (h, w, 3) of the animation, blitted over a static background."""
    fig, moving, update = _scene(record)
    canvas: Any = fig.canvas  # FigureCanvasAgg (untyped blitting methods)
    fig.set_dpi(FRAME_DPI)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    frames: list[Frame] = []
    for k in frame_indices(record, max_frames):
        canvas.restore_region(background)
        update(int(k))
        for artist in moving:
            fig.draw_artist(artist)
        frames.append(np.asarray(canvas.buffer_rgba())[:, :, :3].copy())
    return frames


def write_gif(frames: list[Frame], path: Path, fps: int) -> Path:
    """Frames as an endlessly looping GIF (one shared 128-colour palette)."""
    images = [Image.fromarray(f) for f in frames]
    palette = images[len(images) // 2].quantize(colors=128, method=Image.Quantize.FASTOCTREE)
    indexed = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    indexed[0].save(path, save_all=True, append_images=indexed[1:],
                    duration=max(1, round(1000 / fps)), loop=0, optimize=False)
    return path


def write_mp4(frames: list[Frame], path: Path, fps: int, ffmpeg: str) -> Path:
    """Frames as an H.264 MP4 through an ffmpeg pipe (even frame size for yuv420p)."""
    h, w, _ = frames[0].shape
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", f"{w}x{h}", "-r", str(fps), "-i", "-",
           "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
           str(path)]
    with subprocess.Popen(cmd, stdin=subprocess.PIPE) as proc:
        assert proc.stdin is not None
        for frame in frames:
            proc.stdin.write(np.ascontiguousarray(frame).tobytes())
        proc.stdin.close()
        if proc.wait() != 0:
            raise RuntimeError(f"ffmpeg failed writing {path}")
    return path


FORMATS = (".gif", ".mp4")
"""The animation formats, by file suffix."""


def find_ffmpeg() -> str | None:
    """The ffmpeg executable on the PATH, or None."""
    return shutil.which("ffmpeg")


@style.styled
def animate(record: SimulationRecord, path: str | Path, fps: int = 10,
            max_frames: int = 80, mp4_beside: bool = False) -> Path:
    """Write the animation of ``record`` to ``path``; returns ``path``.

    The suffix of ``path`` chooses the format: ``.gif`` (Pillow) or ``.mp4`` (H.264
    through ffmpeg). With ``mp4_beside`` a GIF gets an MP4 of the same frames next to
    it (same name, suffix ``.mp4``) when ffmpeg is found.

    Args:
        record: the run.
        path: output file, ``.gif`` or ``.mp4``.
        fps: frames per second of the output.
        max_frames: upper bound on the number of frames (subsampled from the fine grid).
        mp4_beside: also write an MP4 beside a GIF when ffmpeg is on the PATH.

    Raises:
        ConfigError: ``path`` has another suffix.
        MissingToolError: an MP4 was asked for and ffmpeg is not on the PATH.
    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError(str(out), f"an animation is written as {' or '.join(FORMATS)}, "
                          f"not {suffix or 'a file without suffix'}")
    ffmpeg = find_ffmpeg()
    if suffix == ".mp4" and ffmpeg is None:
        raise MissingToolError(f"{out}: writing MP4 needs ffmpeg on the PATH and none was "
                               "found; install ffmpeg or ask for a .gif")
    out.parent.mkdir(parents=True, exist_ok=True)
    frames = render_frames(record, max_frames)
    if suffix == ".mp4":
        assert ffmpeg is not None
        return write_mp4(frames, out, fps, ffmpeg)
    write_gif(frames, out, fps)
    if mp4_beside and ffmpeg is not None:
        write_mp4(frames, out.with_suffix(".mp4"), fps, ffmpeg)
    return out
