"""The MuJoCo twin of the configured rig (docs/twin.md): its MJCF model written from the
rig alone (:mod:`psr.twin.mjcf`), and a motion file run in it (:mod:`psr.twin.simulate`).

MuJoCo is an optional dependency (the ``sim`` extra): it is imported inside the functions
that need it, through :func:`mujoco_module`, so ``import psr.twin`` and ``psr --help``
never need it.
"""

from __future__ import annotations

import os

#: What to install when MuJoCo is missing (every command and test of the twin says this).
INSTALL_HINT = "install the sim extra: pip install -e '.[sim]'"


class TwinError(ValueError):
    """The twin cannot run: MuJoCo missing, a model MuJoCo refuses, a video that cannot
    be written. A ValueError, so the command line prints it as one line, exit 1."""


def mujoco_module():
    """``mujoco``, imported on first use; :class:`TwinError` with the install hint without it.

    Offscreen rendering needs a GL backend chosen before the import: EGL (headless)
    unless the user set ``MUJOCO_GL`` or has a display."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"
    try:
        import mujoco
    except ImportError:
        raise TwinError(f"MuJoCo is not installed: {INSTALL_HINT}") from None
    except RuntimeError as err:  # MuJoCo's import refuses a MUJOCO_GL it does not know
        if "MUJOCO_GL" not in str(err):
            raise
        raise TwinError(f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')}: not a renderer MuJoCo knows: set it to egl, "
                        "osmesa or glfw, or unset it") from None
    return mujoco


__all__ = ["INSTALL_HINT", "TwinError", "mujoco_module"]
