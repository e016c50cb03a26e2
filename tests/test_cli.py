import json
import subprocess
import sys

import pytest

from psr.cli import main


def test_forward_json(capsys):
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("roll_deg", "pitch_deg", "yaw_deg", "center", "hinge_deg", "ball_joint_deg", "corners", "converged"):
        assert key in out
    assert out["roll_deg"] == pytest.approx(14.6, abs=0.05)
    assert len(out["corners"]) == 3 and all(len(c) == 3 for c in out["corners"])
    assert out["converged"] is True


@pytest.mark.parametrize("argv, status, message", [
    (["forward", "--l", "1", "--d", "1", "--heights", "2.5", "0", "5"], 1, "no solution"),
    (["forward", "--l", "0.3", "--d", "1", "--heights", "1", "1", "1"], 1, "no home pose"),
    (["forward", "--l", "-1", "--d", "1", "--heights", "1", "1", "1"], 2, "--l"),
])
def test_forward_errors(argv, status, message, capsys):
    assert main(argv) == status
    assert message in capsys.readouterr().err


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "psr", "forward", "--l", "1", "--d", "1", "--heights",
                          "2", "2.5", "2.5"], capture_output=True, text=True)
    assert run.returncode == 0
    assert "pitch" in run.stdout and "-16.9" in run.stdout


def test_workspace_json(capsys, tmp_path):
    plot = tmp_path / "w.png"
    argv = ["workspace", "--l", "0.975", "--d", "1.15", "--gamma", "30", "--n", "120", "--json", "--plot", str(plot),
            "--polygon", "-3.84,54 3.84,54 44.02,-29.71 38.26,-38 -38.26,-38 -44.02,-29.71"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("area_deg2", "pieces", "roll_range_deg", "pitch_range_deg", "max_abs_yaw_deg", "polygon_area_deg2"):
        assert key in out
    assert out["pieces"] == 1 and out["constraints"]["ball_joint"] is True
    assert out["roll_range_deg"][0] == pytest.approx(-out["roll_range_deg"][1])
    assert out["polygon_area_deg2"] <= out["area_deg2"] + 1e-9
    # the boundary rule beside the paper's (area_deg2, whole cells): at n = 120 within 0.2 % of
    # this design's converged ball-joint area, 2856.4 deg^2 (the boundary rule at n = 800)
    assert out["boundary_area_deg2"] == pytest.approx(2856.4, rel=2e-3) and out["area_deg2"] < 2800
    assert out["polygon_area_deg2"] < out["boundary_polygon_area_deg2"] <= out["boundary_area_deg2"]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, status, message", [
    (["workspace", "--l", "1", "--d", "1", "--eq16", "2"], 2, "--eq16"),
    (["workspace", "--l", "1", "--d", "1", "--n", "1"], 2, "--n"),
    (["workspace", "--l", "1", "--d", "1", "--polygon", "0,0 1,1 1,0 0,1"], 1, "polygon"),
])
def test_workspace_errors(argv, status, message, capsys):
    assert main(argv) == status
    assert message in capsys.readouterr().err


def test_version(capsys):
    from psr import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"psr {__version__}"


def test_forward_names_the_centre_axes_as_the_workspace_does(capsys):
    """Surge is the centre's y and sway its x (docs/model.md, workspace.surge_sway); the
    forward command's centre line and the model's docstring said (surge, sway) for (x, y)."""
    import re

    from psr import model
    from psr.forward import forward
    from psr.design import Design

    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2.2", "2.6", "2.4"]) == 0
    line = next(s for s in capsys.readouterr().out.splitlines() if s.startswith("centre"))
    names = re.search(r"\((.*)\)", line).group(1)
    labelled = dict(zip((n.strip() for n in names.split(":")[-1].split(",")), map(float, line.split()[1:4])))
    center = forward(Design(1.0, 1.0), [2.2, 2.6, 2.4]).center
    assert labelled["surge"] == pytest.approx(center[1], abs=1e-4) and abs(center[1]) > 1e-3
    assert labelled["sway"] == pytest.approx(center[0], abs=1e-4) and abs(center[0] - center[1]) > 1e-3
    assert labelled["heave"] == pytest.approx(center[2], abs=1e-4)
    assert "surge, sway, heave are its x, y, z" not in model.pose.__doc__
    assert "sway, surge, heave are its x, y, z" in model.pose.__doc__
