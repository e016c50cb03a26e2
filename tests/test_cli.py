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


@pytest.mark.parametrize("argv, message", [
    (["forward", "--l", "1", "--d", "1", "--heights", "2.5", "0", "5"], "no solution"),
    (["forward", "--l", "0.3", "--d", "1", "--heights", "1", "1", "1"], "no home pose"),
    (["forward", "--l", "-1", "--d", "1", "--heights", "1", "1", "1"], "'l'"),
])
def test_forward_errors(argv, message, capsys):
    assert main(argv) == 1
    assert message in capsys.readouterr().err


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "psr", "forward", "--l", "1", "--d", "1", "--heights",
                          "2", "2.5", "2.5"], capture_output=True, text=True)
    assert run.returncode == 0
    assert "pitch" in run.stdout and "-16.9" in run.stdout
