"""The twin's run of a motion file (psr.twin.simulate): tracking, uncommanded motion, forces."""

from __future__ import annotations

import numpy as np

from .common import new_figure, save_figure


def plot_simulation(sim, path) -> None:
    """Four panels over file time: each slider's tracking error in steps against the
    one-step rule, the platform's yaw, its surge and sway, and each belt's force.

    ``sim`` is a :class:`psr.twin.simulate.Simulation` (read here by its attributes:
    this layer imports nothing above it)."""
    run = sim.run
    plt, fig, _ = new_figure(figsize=(8.0, 8.0))
    fig.clf()
    axes = fig.subplots(4, 1, sharex=True)
    t = run.t_s
    colors = ("tab:blue", "tab:orange", "tab:green")
    err = run.tracking_error_m / run.step_m
    for i in range(3):
        axes[0].plot(t, err[:, i], lw=1, color=colors[i], label=f"slider {i + 1}")
        axes[3].plot(t, run.force_n[:, i], lw=1, color=colors[i])
    for s in (-1, 1):
        axes[0].axhline(s, color="tab:red", ls="--", lw=1, label="one step (lost beyond)" if s > 0 else None)
    axes[0].set_ylabel("tracking error\n(steps)")
    axes[1].plot(t, run.yaw_deg, lw=1, color="k")
    axes[1].set_ylabel("yaw (deg)")
    axes[2].plot(t, run.surge_m * 1e3, lw=1, color="tab:purple", label="surge (y)")
    axes[2].plot(t, run.sway_m * 1e3, lw=1, color="tab:brown", label="sway (x)")
    axes[2].set_ylabel("surge, sway\n(mm)")
    axes[3].set_ylabel("belt force (N)")
    axes[3].set_xlabel("t (s, file time)")
    for a in axes:
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=4, loc="upper right")
    axes[2].legend(fontsize=8, ncol=2, loc="upper right")
    worst = float(np.max(np.abs(err))) if err.size else 0.0
    fig.suptitle(f"the MuJoCo twin: tracking error max {worst:.3f} steps, lost steps {list(map(int, run.lost_steps))}, "
                 f"{len(run.contacts)} contacts;\nagainst the {sim.against}: roll-pitch error max "
                 f"{sim.max_pose_error_deg:.4f} deg, heave {sim.max_heave_error_m * 1e3:.3f} mm", fontsize=9)
    save_figure(plt, fig, path)
