"""The robust designs' figure (``reports/figures/robust.png``, psr/robust.py): the
nominal and the robust score around each table's optima, the tolerance boxes drawn."""

from __future__ import annotations

import numpy as np

from . import common
from .common import new_figure

#: Each optimum's marker: (kind in reports/robust.csv, marker, label).
_MARKERS = (("nominal_optimum", "*", "nominal optimum"), ("robust_optimum", "D", "robust optimum"))


def plot_robust(maps, robust, half_widths: dict, path) -> None:
    """Per table (a row of panels): the study's score (left) and the robust score, its
    worst case over the tolerance box (right), over the (l, d) mesh of ``maps``
    (:data:`psr.robust.MAP_COLUMNS`; Table III at the robust optimum's gamma); on both the
    nominal and the robust optimum of ``robust`` (``reports/robust.csv``), each one's
    tolerance box (``half_widths[table]``: the (l, d) half-widths, units of r) and the
    worst point found in it. Blank where the score is infeasible."""
    plt, fig, _ = new_figure(figsize=(11.0, 9.6))
    fig.clf()
    tables = [t for t in ("II", "III") if t in set(maps["table"])]
    axes = np.atleast_2d(fig.subplots(len(tables), 2))
    for row, table in zip(axes, tables):
        m = maps[maps["table"] == table]
        ls, ds = np.sort(m["l"].unique()), np.sort(m["d"].unique())
        r = robust[robust["table"] == table]
        z = {c: m.pivot(index="d", columns="l", values=c).reindex(index=ds, columns=ls).to_numpy(float)
             for c in ("area_deg2", "robust_area_deg2")}
        # one colour scale for both panels of a table: the robust score is never above the nominal one
        finite = np.concatenate([v[np.isfinite(v)] for v in z.values()])
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        for ax, (column, what) in zip(row, (("area_deg2", "nominal score"), ("robust_area_deg2", "robust score"))):
            mesh = ax.pcolormesh(ls, ds, np.ma.masked_invalid(z[column]), shading="nearest", cmap="viridis",
                                 vmin=lo, vmax=hi)
            fig.colorbar(mesh, ax=ax, label="area (deg$^2$)", shrink=0.85)
            for kind, marker, label in _MARKERS:
                o = r[r["kind"] == kind]
                if o.empty:
                    continue
                o = o.iloc[0]
                hl, hd = half_widths[table][:2]
                ax.add_patch(plt.Rectangle((o["l"] - hl, o["d"] - hd), 2 * hl, 2 * hd, fill=False, ec="white",
                                           lw=1.2, ls="--" if kind == "nominal_optimum" else "-", gid=f"box {kind}"))
                ax.plot([o["l"]], [o["d"]], marker, color="white", mec="black", ms=11 if marker == "*" else 7,
                        label=f"{label}: {o['area_deg2']:.1f}, worst {o['robust_area_deg2']:.1f}", gid=kind)
                ax.plot([o["worst_l"]], [o["worst_d"]], "x", color="tab:red", ms=7, mew=1.5,
                        label="worst point in its box" if kind == "robust_optimum" else None, gid=f"worst {kind}")
            ax.set_xlim(ls[0], ls[-1])
            ax.set_ylim(ds[0], ds[-1])
            ax.set_xlabel("arm length l (r)")
            ax.set_ylabel("platform edge d (r)")
            g = m["gamma_deg"].iloc[0]
            scope = "area inside the polygon" if table == "II" else f"ball-joint area at gamma = {g:.2f}"
            ax.set_title(f"Table {table}: {what}, {scope}", fontsize=9)
            ax.legend(fontsize=7, loc="lower left")
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)
