"""Figures of motion: profiles over time (paper Figs. 7-8), a boat on its sea, the
replay of a motion file against its profile, the rig against its IMU, and the rig
itself at a pose (Fig. 6b) or following a profile (a GIF)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import common
from .common import GIF_MARK, new_figure


def _profile_axes(container, profile, title):
    """Roll, pitch and heave over time on three stacked axes of ``container``."""
    axes = container.subplots(3, 1, sharex=True)
    for a, values, label in zip(axes, (profile.roll_deg, profile.pitch_deg, profile.heave_m),
                                ("roll (deg)", "pitch (deg)", "heave (m)")):
        a.plot(profile.t_s, values, lw=1)
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title, fontsize=10)
    return axes


def plot_profile(profile, path, title: str | None = None) -> None:
    """Roll, pitch and heave of a motion profile over time (paper Figs. 7-8)."""
    plt, fig, ax = new_figure(figsize=(8.0, 5.5))
    fig.clf()
    _profile_axes(fig, profile, title or f"motion profile: {profile.meta.get('generator', '')}")
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)


def plot_boat_profile(profile, sea, hull, path, title: str | None = None) -> None:
    """Paper Fig. 8: the ocean surface at t = 0 with the hull's three points, and the
    boat's roll, pitch and heave over time."""
    from ..waves import surface_grid

    plt, fig, _ = new_figure(figsize=(12.0, 5.0))
    fig.clf()
    left, right = fig.subfigures(1, 2, width_ratios=[1, 1.3])
    ax = left.subplots()
    x, y, eta = surface_grid(sea, 0.0)
    step = x[1] - x[0]
    im = ax.imshow(eta, origin="lower", extent=(x[0], x[-1] + step, y[0], y[-1] + step), cmap="Blues_r")
    left.colorbar(im, ax=ax, label="surface height (m)", shrink=0.8)
    px, py = hull.points(0.0)
    ax.plot(np.append(px[0], px[0, 0]) % sea.domain_m, np.append(py[0], py[0, 0]) % sea.domain_m, "r.-", ms=6,
            label="hull: bow, sterns")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("ocean surface at t = 0", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    _profile_axes(right, profile, title or "boat motion")
    common.save_figure(plt, fig, path)


def plot_replay(profile, replayed: dict, path, tolerance_deg: float = 0.05) -> None:
    """Commanded against replayed roll, pitch and heave (paper Fig. 7 analogue) and, with
    a profile, a fourth panel of the roll-pitch error over time against the tolerance.
    One legend below the panels, off the data."""
    plt, fig, _ = new_figure(figsize=(8.0, 7.0 if profile is not None else 5.8))
    fig.clf()
    rows = 4 if profile is not None else 3
    axes = fig.subplots(rows, 1, sharex=True, height_ratios=[1, 1, 1, 0.9][:rows])
    for a, key, label in zip(axes, ("roll_deg", "pitch_deg", "heave_m"), ("roll (deg)", "pitch (deg)", "heave (m)")):
        if profile is not None:
            a.plot(profile.t_s, getattr(profile, key), lw=2, color="tab:blue", label="commanded")
        a.plot(replayed["t_s"], replayed[key], lw=1, color="tab:red", label="replayed from the steps")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    if profile is not None:
        t = np.asarray(replayed["t_s"], float)
        err = np.hypot(np.asarray(replayed["roll_deg"]) - profile.roll_deg,
                       np.asarray(replayed["pitch_deg"]) - profile.pitch_deg)
        e = axes[3]
        e.plot(t, err, lw=1, color="k", label="roll-pitch error")
        e.axhline(tolerance_deg, color="tab:red", ls="--", lw=1.2, label=f"tolerance {tolerance_deg:g} deg")
        e.set_ylim(0, max(1.15 * tolerance_deg, 1.05 * float(np.nanmax(err, initial=0.0))))
        e.set_ylabel("error (deg)")
        e.grid(alpha=0.3)
        over = np.nonzero(~(err <= tolerance_deg))[0]
        e.set_title(f"roll-pitch error: max {np.nanmax(err, initial=0.0):.4f} deg, "
                    f"RMS {np.sqrt(np.nanmean(err ** 2)):.4f} deg"
                    + (f"; over the tolerance from t = {t[over[0]]:.2f} s" if over.size else ", within the tolerance"),
                    fontsize=9)
    if "max_error_deg" in replayed:
        title = (f"replay: max error {replayed['max_error_deg']:.4f} deg, RMS {replayed['rms_error_deg']:.4f} deg"
                 + (f", heave {replayed['max_heave_error_m'] * 1e3:.2f} mm" if "max_heave_error_m" in replayed else ""))
    else:
        title = f"replay of {len(replayed['t_s'])} profile ticks (no profile to compare with)"
    fig.suptitle(title, fontsize=10)
    handles, names = [], []
    for a in axes:
        for h, n in zip(*a.get_legend_handles_labels()):
            if n not in names:
                handles.append(h)
                names.append(n)
    fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)


def plot_imu_comparison(result: dict, path) -> None:
    """Commanded against measured (IMU) roll and pitch after alignment (paper Fig. 7)."""
    plt, fig, _ = new_figure(figsize=(8.0, 4.5))
    fig.clf()
    axes = fig.subplots(2, 1, sharex=True)
    for k, (a, axis) in enumerate(zip(axes, ("roll", "pitch"))):
        a.plot(result["t_s"], result["commanded"][:, k], color="tab:blue", lw=1.5, label="commanded")
        a.plot(result["t_s"], result["measured"][:, k], color="tab:red", lw=1, label="IMU, aligned")
        a.set_ylabel(f"{axis} (deg)")
        a.grid(alpha=0.3)
        a.set_title(f"{axis}: mean |error| {result['mean_abs_error_deg'][axis]:.2f} deg, "
                    f"SD {result['std_error_deg'][axis]:.2f} deg", fontsize=9)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel(f"time (s); IMU start offset {result['start_offset_s']:.1f} s")
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)


def marker_path(path):
    """``path`` (a scatter's marker) whose extents are its control points' box, which holds
    the curve: Collection.draw asks a single marker's extents only to see that it is
    smaller than the figure (it then stamps it at each point), and the exact extents of a
    circle's Bezier segments took a sixth of an animation frame. Drawn the same."""
    from matplotlib.path import Path
    from matplotlib.transforms import Bbox

    class MarkerPath(Path):
        def get_extents(self, transform=None, **kwargs):
            v = self.vertices if transform is None else transform.transform(self.vertices)
            return Bbox([v.min(axis=0), v.max(axis=0)])

    return MarkerPath(path.vertices, path.codes)


def draw_rig(ax, rig, corners_r, heights_r):
    """Rails, carriages, arms and platform of the rig at one pose, in metres. Returns a
    function ``move(corners_r, heights_r)`` that puts the same artists at another pose
    (an animation's frames then cost a draw, not a new picture)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from ..design import rail_directions

    r = rig.r_m
    t = rail_directions() * r
    lo, hi = rig.travel_m
    for i in range(3):
        ax.plot([t[i, 0]] * 2, [t[i, 1]] * 2, [lo, hi], color="0.5", lw=3)  # rail
    # no depth shading: it took half of an animation frame's drawing
    carriages = ax.scatter(t[:, 0], t[:, 1], np.zeros(3), color="k", s=30, depthshade=False)
    carriages.set_paths([marker_path(p) for p in carriages.get_paths()])
    arms = [ax.plot([], [], [], color="tab:blue", lw=2)[0] for _ in range(3)]
    edge = ax.plot([], [], [], color="tab:orange", lw=2)[0]
    face = Poly3DCollection([np.zeros((3, 3))], facecolor="tab:orange", edgecolor="none", alpha=0.5)
    ax.add_collection3d(face)

    def move(corners_r, heights_r):
        """Put the pose's artists at (corners_r, heights_r); returns them, lines first,
        then the collections as Axes3D orders them (farthest first)."""
        c = np.asarray(corners_r, float).reshape(3, 3) * r
        h = np.asarray(heights_r, float) * r
        carriages._offsets3d = (t[:, 0], t[:, 1], h)
        for i, arm in enumerate(arms):
            arm.set_data_3d([t[i, 0], c[i, 0]], [t[i, 1], c[i, 1]], [h[i], c[i, 2]])
        tri = np.vstack([c, c[:1]])
        edge.set_data_3d(tri[:, 0], tri[:, 1], tri[:, 2])
        face.set_verts([c])
        return [*arms, edge, carriages, face]

    move(corners_r, heights_r)
    ax.set_xlim(-1.2 * r, 1.2 * r)
    ax.set_ylim(-1.2 * r, 1.2 * r)
    ax.set_zlim(lo, hi)
    ax.set_box_aspect((1, 1, (hi - lo) / (2.4 * r)))
    from matplotlib.ticker import MaxNLocator

    # few, small tick labels: the 3-D axes are narrow; y drops its lowest, which would
    # meet x's highest at the corner the default view puts in front
    ax.xaxis.set_major_locator(MaxNLocator(3))
    y = MaxNLocator(3).tick_values(-1.2 * r, 1.2 * r)
    ax.set_yticks(y[(y > -1.2 * r) & (y <= 1.2 * r)][1:])
    ax.zaxis.set_major_locator(MaxNLocator(3))
    ax.tick_params(labelsize=7, pad=1)
    ax.set_xlabel("x (m)", fontsize=8, labelpad=2)
    ax.set_ylabel("y (m)", fontsize=8, labelpad=2)
    ax.set_zlabel("z (m)", fontsize=8, labelpad=2)
    return move


def plot_rig(rig, corners_r, heights_r, path, title: str = "") -> None:
    """A 3-D picture of the rig at a pose: rails, carriages, arms, platform (paper Fig. 6b)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5, 7))
    ax = fig.add_subplot(projection="3d")
    draw_rig(ax, rig, corners_r, heights_r)
    ax.set_title(title, fontsize=9)
    common.save_figure(plt, fig, path)


#: The animation's frame: 400 x 550 pixels.
ANIMATION_INCHES, ANIMATION_DPI = (4, 5.5), 100

#: The longest GIF, in frames, before its frame rate drops (Pillow holds every frame,
#: about 0.2 MB each at the animation's 400 x 550 pixels, until it writes the file).
MAX_GIF_FRAMES = 1500


def frame_plan(t_s, fps: float = 10.0, max_frames: int | None = MAX_GIF_FRAMES, min_frame_s: float = 0.02):
    """The samples a real-time GIF shows and each frame's duration in milliseconds.

    Frames come at ``fps`` of profile time; frame j shows the first sample at or after
    its time, for the profile time up to the next frame's sample (the last one up to the
    final sample), so each frame appears when its sample's time has passed since the
    start and the durations add up to the profile's duration ``t_s[-1] - t_s[0]`` (to the
    GIF's 10 ms). A profile sampled more slowly than ``fps`` gets a frame per sample. The
    rate drops to keep at most ``max_frames`` frames (None: no limit), and to keep frames
    at least ``min_frame_s`` long (viewers slow shorter ones down).
    """
    if not float(fps) > 0 or (max_frames is not None and not max_frames >= 1):
        raise ValueError(f"an animation needs fps > 0 and max_frames >= 1, got fps={fps!r}, max_frames={max_frames!r}")
    t = np.asarray(t_s, float)
    total = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    if len(t) < 2 or not total > 0:
        return np.array([0]), np.array([100])
    rate = min(float(fps), 1.0 / min_frame_s)
    if max_frames is not None and total * rate > max_frames:
        rate = max_frames / total
    count = max(1, int(np.ceil(total * rate - 1e-9)))
    elapsed = t - t[0]
    # a sample within rounding of a frame's time is that frame's (t = k / 10 is not exact)
    first = np.searchsorted(elapsed, np.arange(count) / rate - 1e-9 * max(total, 1.0))
    bounds = np.unique(np.append(first, len(t) - 1))
    cs = np.round(elapsed[bounds] * 100).astype(int)  # centiseconds, the GIF's unit
    keep = np.append(np.diff(cs) > 0, True)  # a frame that would last 0 cs is none
    bounds, cs = bounds[keep], cs[keep]
    if len(bounds) < 2:
        return np.array([0]), np.array([max(10, int(round(total * 100)) * 10)])
    return bounds[:-1], np.diff(cs) * 10


class Palette:
    """A GIF palette of the 255 commonest colours of sample frames, and the exact or nearest
    entry of any colour (a lookup table over 24-bit colour, filled as colours appear)."""

    def __init__(self, samples):
        colours = np.concatenate([self._keys(im) for im in samples])
        keys, counts = np.unique(colours, return_counts=True)
        # 255: Pillow marks a delta frame's unchanged pixels with a free entry (smaller files)
        self.keys = keys[np.argsort(-counts, kind="stable")][:255]
        self.rgb = self._rgb(self.keys)
        self.table = np.full(1 << 24, -1, np.int16)
        self.table[self.keys] = np.arange(len(self.keys))
        flat = np.zeros(768, np.uint8)
        flat[:self.rgb.size] = self.rgb.ravel()
        self.flat = flat.tobytes()

    @staticmethod
    def _keys(image) -> np.ndarray:
        """An RGBA image's colours as integers R + 256 G + 65536 B (its bytes read as
        little-endian words, alpha masked off)."""
        return np.frombuffer(image.tobytes(), "<u4") & 0xFFFFFF

    @staticmethod
    def _rgb(keys) -> np.ndarray:
        return np.stack([keys & 255, (keys >> 8) & 255, (keys >> 16) & 255], axis=1).astype(np.int32)

    def image(self, image, like=None):
        """``image`` (RGBA, opaque) in this palette, as a Pillow "P" image. ``like``: the
        (keys, index) of an image it mostly equals (an animation's background): only the
        pixels that differ from it are looked up (the 16 M-entry table's gathers over a
        whole frame were a quarter of a frame's time), to the same result."""
        from PIL import Image

        if like is not None:
            words = np.frombuffer(image.tobytes(), "<u4")  # RGBA as is: a pixel equal in these is equal
            changed = np.flatnonzero(words != like[0])
            index = like[1].copy()
            index[changed] = self._index(words[changed] & 0xFFFFFF)
        else:
            index = self._index(self._keys(image)).astype(np.uint8)
        out = Image.frombytes("P", image.size, index.tobytes())
        out.putpalette(self.flat)
        return out

    def like(self, image):
        """The (words, index) of ``image`` for :meth:`image`'s ``like``."""
        return np.frombuffer(image.tobytes(), "<u4").copy(), self._index(self._keys(image)).astype(np.uint8)

    def _index(self, keys):
        index = self.table[keys]
        missing = index < 0
        if missing.any():
            new = np.unique(keys[missing])
            rgb = self._rgb(new)
            self.table[new] = np.argmin(((rgb[:, None, :] - self.rgb[None]) ** 2).sum(axis=2), axis=1)
            index = self.table[keys]
        return index


def _title_stamp(title, renderer, height_px: int):
    """A function ``stamp(image, text)`` that writes ``text`` where matplotlib placed
    ``title``, in its font and size (Pillow's text is about 0.1 ms a frame; matplotlib's
    layout of a new string took 5 ms)."""
    from matplotlib import font_manager
    from matplotlib.colors import to_rgb
    from PIL import ImageDraw, ImageFont

    box = title.get_window_extent(renderer)
    size_px = title.get_fontsize() * renderer.dpi / 72
    font = ImageFont.truetype(font_manager.findfont(title.get_fontproperties()), size_px)
    # matplotlib's box is the text's full line (ascent to descent); Pillow's anchor "md"
    # is the middle of the descender line
    anchor_xy = ((box.x0 + box.x1) / 2, height_px - box.y0)
    colour = tuple(int(round(255 * c)) for c in to_rgb(title.get_color()))

    def stamp(image, text: str) -> None:
        ImageDraw.Draw(image).text(anchor_xy, text, fill=colour, font=font, anchor="md")

    return stamp


def animate_rig(rig, corners_r, heights_r, t_s, path, fps: float = 10, max_frames: int | None = MAX_GIF_FRAMES) -> None:
    """A GIF of the rig following a series of poses (corners (N, 9), heights (N, 3), unit
    of r) at times ``t_s`` (N, seconds).

    The GIF plays in real time at ``fps`` frames per second of profile time: each frame
    shows the pose at its own time and the GIF lasts as long as the profile
    (``t_s[-1] - t_s[0]``, to the GIF's 10 ms); past ``max_frames`` frames the rate drops
    (:func:`frame_plan`).
    """
    import itertools
    import tempfile

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    from ..files import atomic_write, check_target

    check_target(path)
    frames, durations_ms = frame_plan(t_s, fps, max_frames)
    fig = plt.figure(figsize=ANIMATION_INCHES, dpi=ANIMATION_DPI)
    ax = fig.add_subplot(projection="3d")
    k0 = frames[0]
    move = draw_rig(ax, rig, corners_r[k0], heights_r[k0])
    # the axes, panes, ticks and rails are drawn once; each frame restores them and draws
    # only what moves (a full 3-D draw per frame took 4-5 times as long)
    moving = move(corners_r[k0], heights_r[k0])
    for a in moving:
        a.set_animated(True)
    title = ax.set_title("t = 0.0 s", fontsize=9)  # placed by the full draw, then drawn by Pillow
    canvas = fig.canvas
    canvas.draw()
    renderer = canvas.get_renderer()
    stamp = _title_stamp(title, renderer, canvas.get_width_height()[1])
    title.set_visible(False)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)

    def rgb(k):
        *lines, carriages, face = move(corners_r[k], heights_r[k])
        canvas.restore_region(background)
        for a in lines:
            a.draw(renderer)
        # the collections farthest first, as Axes3D.draw sorts them
        for a in sorted((carriages, face), key=lambda a: a.do_3d_projection(), reverse=True):
            a.draw(renderer)
        im = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba()).copy()
        stamp(im, f"t = {t_s[k]:.1f} s")
        return im

    # One palette for every frame: the 255 commonest colours of three of its frames, each
    # exact (white stays 255), and every other colour to its nearest entry, looked up once.
    # A frame is then a table lookup (about 2 ms) where Pillow's adaptive palette per frame
    # took 19 ms and shifted the greys by a few levels.
    palette = Palette([rgb(k) for k in (frames[0], frames[len(frames) // 2], frames[-1])])
    canvas.restore_region(background)
    still = palette.like(Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba()))

    def render(k):
        return palette.image(rgb(k), like=still)

    try:
        with tempfile.TemporaryDirectory(prefix="psr-gif-") as tmp:
            frames_file = Path(tmp) / "animation.gif"  # Pillow writes a path; the result lands atomically
            # the frames are drawn as Pillow takes them: never all of them in RGB at once
            render(k0).save(frames_file, save_all=True, append_images=map(render, itertools.islice(frames, 1, None)),
                            duration=[int(d) for d in durations_ms], loop=0, **GIF_MARK)
            atomic_write(path, frames_file.read_bytes())
    finally:
        plt.close(fig)
