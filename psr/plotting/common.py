"""What every figure of :mod:`psr.plotting` shares: a new figure, a roll-pitch region
and its axes, and the one place a figure is written (:func:`save_figure`)."""

from __future__ import annotations

from pathlib import Path

#: The producer mark psr's JPEG and GIF carry as a comment, as matplotlib marks its PNG,
#: PDF and SVG: only a figure with it is replaced unasked (psr.files.written_kind).
JPEG_MARK = {"comment": b"Matplotlib, psr"}
GIF_MARK = {"comment": b"Matplotlib, psr"}


def new_figure(figsize=(6.0, 5.4)):
    """``(plt, fig, ax)``: pyplot on the Agg backend (no display needed) and a new figure
    of ``figsize`` inches with one axes, laid out by the constrained engine."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return plt, fig, ax


def draw_region(ax, geometry, **style):
    """Fill a roll-pitch region (a shapely Polygon or MultiPolygon, degrees) on ``ax``
    with ``style`` (matplotlib's ``fill`` keywords), its holes white."""
    for part in getattr(geometry, "geoms", [geometry]):
        if part.is_empty:
            continue
        x, y = part.exterior.xy
        ax.fill(x, y, **style)
        for ring in part.interiors:
            hx, hy = ring.xy
            ax.fill(hx, hy, color="white")


def roll_pitch_axes(ax, title):
    """Label ``ax`` as a roll-pitch plane (degrees, equal aspect, a light grid) titled ``title``."""
    ax.set_xlabel("roll (deg)")
    ax.set_ylabel("pitch (deg)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=10)


def save_figure(plt, fig, path):
    """Write ``fig`` to ``path`` (its format from the suffix, PNG without one) at 130 dpi,
    atomically, and close it. ``path`` must be new or a figure psr wrote
    (:func:`psr.files.check_target`); a JPEG carries :data:`JPEG_MARK`.

    Every figure of psr.plotting is written here, looked up as ``common.save_figure`` when
    it is saved: a test replaces this one attribute to keep the figures it draws
    (tests/conftest.py's ``drawn``)."""
    import io

    from ..files import atomic_write, check_target

    check_target(path)
    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, dpi=130, format=fmt, **({"pil_kwargs": JPEG_MARK} if fmt in ("jpg", "jpeg") else {}))
    plt.close(fig)
    atomic_write(path, buf.getvalue())
