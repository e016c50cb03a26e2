"""The sweep's pose in two parts (issue 25): the lean pose every score reads, the ball-joint
outputs on first use, and near the workspace only where the mounting angles are scored.
Each part must give sweep_pose's values bit for bit, and every score the same numbers."""

import dataclasses

import numpy as np
import pytest
from scipy import ndimage

from psr import Design, compiled, model, objective
from psr import workspace as ws

from helpers import COARSE  # the sweeps fixture: conftest.py


def _split(name):
    fn = getattr(model, name)()
    return [fn.name_out(k) for k in range(fn.n_out())]


def test_the_two_parts_are_sweep_pose():
    """Their outputs are sweep_pose's, no more, no fewer."""
    assert _split("sweep_lean_pose") + _split("sweep_ball_joint") == list(model.SWEEP_OUTPUTS)
    assert {"sweep_lean_pose", "sweep_ball_joint"} <= set(model.POINTWISE)


@pytest.mark.parametrize("name", ["nominal", "built", "fig3b", "big platform"])
def test_the_two_parts_equal_sweep_pose_bit_for_bit(sweeps, name):
    s = sweeps[name]
    params = s.design.params
    whole = ws.grid_outputs("sweep_pose", s.solution, params)
    parts = {**ws.grid_outputs("sweep_lean_pose", s.solution, params),
             **ws.grid_outputs("sweep_ball_joint", s.solution, params)}
    assert set(parts) == set(whole)
    for key, value in whole.items():
        assert np.array_equal(parts[key], value, equal_nan=True), key
        assert np.isfinite(value[s.solved]).all() or key.startswith("gamma")
    # and CasADi's own evaluation of the parts (the path without a compiler) at the solved points
    ok = s.solved
    x, h = s.solution.corners[ok], s.solution.heights[ok]
    for part in ("sweep_lean_pose", "sweep_ball_joint"):
        slow = compiled.evaluate(part, x, h, params, use_compiled=False)
        for key, value in zip(_split(part), slow):
            assert np.array_equal(value.reshape(whole[key][ok].shape), whole[key][ok]), (part, key)


def test_ball_joint_fields_are_evaluated_on_first_use(monkeypatch, tiny_study):
    """A sweep evaluates the lean pose; Table II's score reads nothing more; the first read of
    a ball-joint field evaluates sweep_ball_joint once, sweep_pose's values."""
    calls = []
    real = ws.grid_outputs

    def counted(name, solution, params, **kwargs):
        calls.append(name)
        return real(name, solution, params, **kwargs)

    monkeypatch.setattr(ws, "grid_outputs", counted)
    study = tiny_study[0]
    assert objective.design_scores(study, "II", 0.975, 1.125)[0][1]
    assert calls == ["sweep_lean_pose"]
    s = ws.sweep(Design(0.975, 1.15), COARSE)
    assert calls[1:] == ["sweep_lean_pose"]
    whole = real("sweep_pose", s.solution, s.design.params)
    assert np.array_equal(s.arm_dot_z, whole["arm_dot_z"], equal_nan=True)
    assert np.array_equal(s.gamma_min_deg, np.degrees(whole["gamma_min"]), equal_nan=True)
    assert np.array_equal(s.gamma_max_deg, np.degrees(whole["gamma_max"]), equal_nan=True)
    assert calls[2:] == ["sweep_ball_joint"]  # once, for all three
    given = ws.Sweep(s.design, s.grid, s.solution, s.roll_deg, s.pitch_deg, s.arm_dot_rail, s.arm_dot_normal,
                     s.arm_normal_cos, s.gamma_min_deg, s.gamma_max_deg, s.arm_dot_z)
    assert given.gamma_min_deg is s.gamma_min_deg and given.arm_dot_z is s.arm_dot_z
    assert calls[3:] == []
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.gamma_min_deg = None
    # evaluated at once, in one pass with the rest (what the sweep and Table III ask): the same bits
    now = ws.sweep(s.design, COARSE, solution=s.solution, ball_joint=True)
    assert calls[3:] == ["sweep_pose"]
    for name in ("roll_deg", "pitch_deg", "arm_dot_rail", "arm_dot_normal", "arm_normal_cos", "gamma_min_deg",
                 "gamma_max_deg", "arm_dot_z"):
        assert np.array_equal(getattr(now, name), getattr(s, name), equal_nan=True), name
    assert objective.design_scores(study, "III", 0.975, 1.125, (30.0,))[0][1]
    assert calls[4:] == ["sweep_pose"]


#: Designs (l, d, ball-joint limit) and constraints whose mounting angles are scored: cut
#: cells, Eq. 14's clearance, Eq. 15, a disjoint workspace, and with a 50 degree limit folds
#: at some angles (the exact-union path).
NEAR = [((1.0, 1.0, 30.0), ws.Constraints(eq16=None)), ((1.0, 1.0, 30.0), ws.Constraints()),
        ((0.975, 1.15, 30.0), ws.Constraints()), ((0.975, 1.15, 30.0), ws.Constraints(eq14_margin=0.02)),
        ((1.1, 1.15, 30.0), ws.Constraints(eq15=True, eq16=None)), ((1.1, 1.15, 30.0), ws.Constraints()),
        ((1.0, 1.0, 50.0), ws.Constraints()), ((1.0, 0.6, 45.0), ws.Constraints())]


@pytest.mark.parametrize("design, constraints", NEAR)
def test_mounting_angles_scored_near_the_workspace_are_the_same_numbers(design, constraints, monkeypatch):
    """mounting_angle_scores evaluates the ball joint only at the points its cells read (the
    corners of cells with a corner where the other constraints hold): the same areas and
    pieces, ==, as from the whole grid's values, at every angle, the exact-union ones too."""
    l, d, limit = design
    s = ws.sweep(Design(l, d, ball_joint_limit_deg=limit), COARSE)
    gammas = np.arange(0.0, 61.0, 2.5)
    fresh = ws.Sweep(s.design, s.grid, s.solution, s.roll_deg, s.pitch_deg, s.arm_dot_rail, s.arm_dot_normal,
                     s.arm_normal_cos)
    unions = []
    real = ws.boundary_areas
    monkeypatch.setattr(ws, "boundary_areas", lambda *a, **k: unions.append(k) or real(*a, **k))
    near = ws.mounting_angle_scores(fresh, constraints, gammas)
    assert fresh.__dict__.get("gamma_min_deg") is None  # the whole grid's never evaluated
    folds = len(unions)
    s.gamma_min_deg, s.gamma_max_deg, s.arm_dot_z  # noqa: B018 (the whole grid's, read first)
    whole = ws.mounting_angle_scores(s, constraints, gammas)
    for a, b in zip(near, whole):
        assert a.tolist() == b.tolist()
    assert near[1].max() > 100
    # the points kept are the solved corners of the cells touching the base workspace, and
    # every value there is the whole grid's
    (gmin, gmax, w), = [v for k, v in fresh._cache.items() if k[0] == "ball joint near"]
    kept = ~np.isnan(w[..., 0])
    base = s.valid(constraints)
    assert np.array_equal(kept, ndimage.binary_dilation(base, np.ones((3, 3), bool)) & s.solved)
    if constraints.eq16 is not None:  # (Eq. 14 alone holds at every solved point of the nominal design)
        assert (s.solved & ~kept).sum() > 0.05 * s.solved.sum()
    for got, want in ((gmin, s.gamma_min_deg), (gmax, s.gamma_max_deg), (w, s.arm_dot_z)):
        assert np.array_equal(got[kept], want[kept], equal_nan=True)
    if limit > 30:
        assert folds > 0  # the exact-union path ran on the near values


def test_table_scores_equal_with_and_without_the_near_pose(tiny_study):
    """design_scores (Table III) on a fresh sweep equals the same on whole-grid values."""
    study = tiny_study[0]
    gammas = (20.0, 30.0, 40.0)
    for l, d in ((0.975, 1.125), (1.0, 1.15)):
        cache = {}
        near = objective.design_scores(study, "III", l, d, gammas, sweeps=cache)
        s = cache[(l, d)]
        s.gamma_min_deg  # noqa: B018
        again = objective.design_scores(study, "III", l, d, gammas, sweeps={(l, d): s})
        assert near == again and any(ok for _, ok in near)
