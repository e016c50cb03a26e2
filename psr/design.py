"""The design of a 3-PSR mechanism: rail radius, arm length, platform edge, ball joint.

Lengths are in the same unit as the rail radius ``r`` (the study works in r = 1; a rig
in metres sets ``r`` in metres). Angles are in degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

#: Angles of rails 1, 2, 3 around the z axis, degrees (docs/model.md, "Frame and parts").
RAIL_ANGLES_DEG = (90.0, -30.0, 210.0)
#: The bound on lengths in units of r: a design's l and d at most this, a slider height
#: within this of the origin (the config schema's ``arm_length_r``, ``platform_edge_r``
#: and ``slider_grid`` heights; the command line's): further out the heights' rounding
#: reaches the arms' length.
MAX_LENGTH_R = 1000.0


class DesignError(ValueError):
    """A design parameter is out of its domain."""


class NoHomePose(ValueError):
    """The arms cannot reach the platform corners even with all sliders level."""


def rail_directions() -> np.ndarray:
    """Unit base vectors t_i of the three rails, shape (3, 3), one row per rail."""
    a = np.radians(RAIL_ANGLES_DEG)
    return np.stack([np.cos(a), np.sin(a), np.zeros(3)], axis=1)


def _check_positive(name: str, value: float) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise DesignError(f"design parameter {name!r} must be a number, got {value!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise DesignError(f"design parameter {name!r} must be a positive finite length, got {value!r}")
    return value


@dataclass(frozen=True)
class Design:
    """One 3-PSR design.

    Parameters
    ----------
    l : float
        Arm length, in the unit of ``r``.
    d : float
        Platform edge length (equilateral triangle), in the unit of ``r``.
    r : float
        Rail radius: the rails stand on a circle of this radius. Default 1.
    gamma_deg : float
        Ball-joint mounting angle: the joint's axis leans outward from the rail
        direction by this angle, degrees in [0, 90]. Default 30 (the built rig).
    ball_joint_limit_deg : float
        Largest angle the ball joint allows between arm and mounting axis, degrees
        in (0, 90). Default 30 (the prototype's joint).
    """

    l: float
    d: float
    r: float = 1.0
    gamma_deg: float = 30.0
    ball_joint_limit_deg: float = 30.0

    def __post_init__(self) -> None:
        for name in ("l", "d", "r"):
            object.__setattr__(self, name, _check_positive(name, getattr(self, name)))
        for name, lo, hi, closed in (("gamma_deg", 0.0, 90.0, True), ("ball_joint_limit_deg", 0.0, 90.0, False)):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise DesignError(f"design parameter {name!r} must be a number, got {value!r}") from None
            ok = (lo <= value <= hi) if closed else (lo < value < hi)
            if not math.isfinite(value) or not ok:
                span = f"[{lo:g}, {hi:g}]" if closed else f"({lo:g}, {hi:g})"
                raise DesignError(f"design parameter {name!r} must lie in {span} degrees, got {value!r}")
            object.__setattr__(self, name, value)

    @property
    def params(self) -> np.ndarray:
        """The model's parameters (r, l, d, gamma, ball-joint limit; angles in radians), shape (5,)."""
        return np.array([self.r, self.l, self.d, math.radians(self.gamma_deg),
                         math.radians(self.ball_joint_limit_deg)])

    @property
    def circumradius(self) -> float:
        """Distance from the platform centre to a corner, d / sqrt(3)."""
        return self.d / math.sqrt(3.0)

    @property
    def has_home_pose(self) -> bool:
        """Whether an arm spans the gap between rail and corner with the sliders level."""
        return self.l >= abs(self.r - self.circumradius)

    def scaled(self, factor: float) -> "Design":
        """The same design with every length multiplied by ``factor``."""
        factor = _check_positive("factor", factor)
        return replace(self, l=self.l * factor, d=self.d * factor, r=self.r * factor)

    def home_corners(self, height: float = 0.0) -> np.ndarray:
        """Corners c_1, c_2, c_3 with every slider at ``height``, shape (3, 3).

        Corner i points at rail i and hangs below its slider (docs/model.md, "Frame and parts").

        Raises
        ------
        NoHomePose
            If ``l < |r - d/sqrt(3)|``.
        """
        gap = self.r - self.circumradius
        if not self.has_home_pose:
            raise NoHomePose(
                f"no home pose for l={self.l:g}, d={self.d:g}, r={self.r:g}: the arm (l={self.l:g}) "
                f"is shorter than the gap {abs(gap):g} between rail and platform corner"
            )
        drop = math.sqrt(self.l**2 - gap**2)
        t = rail_directions()
        corners = self.circumradius * t
        corners[:, 2] = height - drop
        return corners
