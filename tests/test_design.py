import math

import pytest

from psr import Design, DesignError, NoHomePose


@pytest.mark.parametrize("kwargs, name", [
    (dict(l=0, d=1), "'l'"), (dict(l=1, d=-1), "'d'"), (dict(l=1, d=1, r=float("nan")), "'r'"),
    (dict(l=1, d=1, gamma_deg=91), "'gamma_deg'"), (dict(l=1, d=1, gamma_deg=-1), "'gamma_deg'"),
    (dict(l=1, d=1, ball_joint_limit_deg=0), "'ball_joint_limit_deg'"), (dict(l="x", d=1), "'l'"),
])
def test_invalid_design_names_the_parameter(kwargs, name):
    with pytest.raises(DesignError, match=name):
        Design(**kwargs)


def test_no_home_pose_is_reported():
    design = Design(l=0.3, d=1.0)  # gap r - d/sqrt(3) = 0.42 > l
    assert not design.has_home_pose
    with pytest.raises(NoHomePose, match="no home pose"):
        design.home_corners()


def test_home_pose_geometry():
    design = Design(l=1.0, d=1.0)
    c = design.home_corners(2.0)
    assert math.isclose(abs(c[0, 1]), 1 / math.sqrt(3))
    drop = math.sqrt(1.0 - (1 - 1 / math.sqrt(3)) ** 2)
    assert all(math.isclose(z, 2.0 - drop) for z in c[:, 2])
