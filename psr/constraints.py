"""The physical constraints (docs/model.md, "Physical constraints"): which are in force,
and where they hold at the model's pose outputs.

Low in the stack (numpy only): the workspace, the rig, the lookup table, the inverse
solver and :meth:`psr.forward.Pose.holds` share this one test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np


class WorkspaceError(ValueError):
    """Invalid workspace input: grid, constraint threshold or scoring polygon."""


#: The paper's Eq. 16 threshold: the smallest |det J| / r^3 (conditioning) a valid pose may have.
EQ16_THRESHOLD = 0.45


@dataclass(frozen=True)
class Constraints:
    """Which physical constraints are in force (docs/model.md, "Physical constraints").

    The physical branch is always required. ``eq16`` is the threshold of Eq. 16 in
    [-1, 1], or None where Eq. 16 is not in force. ``ball_joint`` applies the ball-joint
    limit at the mounting angle given to :meth:`psr.workspace.Sweep.valid` (default: the
    design's). ``eq14_margin`` (units of r, >= 0) is the clearance Eq. 14 asks of every
    arm, <s_i - c_i, t_i> >= eq14_margin (psr.robust's ``tolerance.eq14_clearance_mm``);
    0, the default, is the paper's rule exactly.
    """

    eq14: bool = True
    eq15: bool = False
    eq16: float | None = EQ16_THRESHOLD
    ball_joint: bool = False
    eq14_margin: float = 0.0

    def __post_init__(self) -> None:
        if self.eq16 is not None:
            value = float(self.eq16)
            if not (-1.0 <= value <= 1.0):
                raise WorkspaceError(f"Eq. 16 threshold must lie in [-1, 1] (it bounds a cosine), got {self.eq16!r}")
            object.__setattr__(self, "eq16", value)
        margin = float(self.eq14_margin)
        if not (math.isfinite(margin) and margin >= 0.0):
            raise WorkspaceError(f"Eq. 14 margin must be a finite number >= 0 (units of r), got {self.eq14_margin!r}")
        object.__setattr__(self, "eq14_margin", margin)

    def without_ball_joint(self) -> "Constraints":
        """The same constraints but the ball-joint limit (applied on its own, by mounting angle)."""
        return replace(self, ball_joint=False)


#: Each constraint: the pose output it reads (arm axis last) and how that compares with
#: its threshold, arm by arm.
_RULES = {
    "eq14": ("arm_dot_rail", np.greater_equal),
    "eq15": ("arm_dot_normal", np.greater_equal),
    "eq16": ("arm_normal_cos", np.greater_equal),
    "ball_joint": ("ball_joint_deg", np.less_equal),
}


def _every_arm(values: np.ndarray, compare, threshold) -> np.ndarray:
    """compare(values[..., k], threshold) for every arm k (the last axis), all of them.
    Arm by arm: a reduction over a length-3 last axis costs several times more."""
    ok = compare(values[..., 0], threshold)
    for k in range(1, values.shape[-1]):
        ok &= compare(values[..., k], threshold)
    return ok


def holds_one(pose: dict, name: str, threshold: float) -> np.ndarray:
    """Where constraint ``name`` ("eq14", "eq15", "eq16" or "ball_joint") holds at every
    arm with ``threshold`` (0 for Eqs. 14 and 15, Eq. 16's threshold, the ball-joint limit
    in degrees); NaN fails."""
    output, compare = _RULES[name]
    with np.errstate(invalid="ignore"):
        return _every_arm(pose[output], compare, threshold)


def holds(pose: dict, constraints: Constraints, ball_joint_limit_deg: float) -> np.ndarray:
    """Where the constraints in force hold, from the model's pose outputs (arrays with the
    arm axis last), the ball joint by its angle at the pose's own mounting angle."""
    ok = np.ones(pose["arm_dot_rail"].shape[:-1], bool)
    if constraints.eq14:
        ok &= holds_one(pose, "eq14", constraints.eq14_margin)
    if constraints.eq15:
        ok &= holds_one(pose, "eq15", 0)
    if constraints.eq16 is not None:
        ok &= holds_one(pose, "eq16", constraints.eq16)
    if constraints.ball_joint:
        ok &= holds_one(pose, "ball_joint", ball_joint_limit_deg)
    return ok
