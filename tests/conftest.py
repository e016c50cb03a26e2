import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402

# A coarser lookup table than the rig's (0.0125 r instead of 0.005 r) keeps the suite
# fast; the exact queries do not depend on its resolution, only their warm start does.
SMALL_RIG_CONFIG = {"rig": {"lookup_table": {"increments": 400}}}


@pytest.fixture(scope="session")
def solver():
    """Inverse solver for the default rig on the coarse table."""
    from psr import lookup
    from psr.inverse import InverseSolver
    from psr.rig import rig_from_config

    rig = rig_from_config(SMALL_RIG_CONFIG)
    return InverseSolver(rig, lookup.build(rig))


@pytest.fixture
def drawn(monkeypatch):
    """The figures psr.plotting's functions save, drawn at their own dpi, to inspect."""
    from psr import plotting

    figures = []
    save = plotting._save

    def keep(plt, fig, path):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        save(plt, fig, path)
        FigureCanvasAgg(fig)  # closing the figure left it without a canvas to draw on
        fig.canvas.draw()
        figures.append(fig)

    monkeypatch.setattr(plotting, "_save", keep)
    return figures


# == fixtures shared by the workspace and hostile-export tests (moved from test_workspace.py
# and test_hostile_export.py: a test module never imports another) ==========================

@pytest.fixture(scope="module")
def sweeps():
    """Sweeps of five designs on helpers.COARSE, by name (tests/test_workspace.py's CASES)."""
    from psr import Design
    from psr import workspace as ws

    from helpers import COARSE

    designs = {"nominal": Design(1.0, 1.0), "built": Design(0.975, 1.15), "fig3b": Design(1.1, 1.15),
               "small platform": Design(1.0, 0.6), "big platform": Design(0.6, 1.4)}
    return {name: ws.sweep(d, COARSE) for name, d in designs.items()}


@pytest.fixture(scope="module")
def world(solver, tmp_path_factory):
    """A config, its lookup table, a short profile and the motion files exported from it."""
    import numpy as np
    import yaml

    from psr import export, motion

    d = tmp_path_factory.mktemp("hostile")
    cfg = d / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    table = d / "table.npz"
    solver.table.save(table)
    t = np.arange(120) / 10
    profile = motion.Profile(t, 8 * np.sin(0.6 * t), 5 * np.sin(0.4 * t + 1), 0.3 * np.sin(0.5 * t),
                             {"tick_hz": 10.0, "generator": "test"})
    prof = d / "p.profile.csv"
    motion.write_profile(profile, prof)
    steps, gcode = d / "p.steps.csv", d / "p.gcode"
    export.export(solver, profile, {"steps": steps, "gcode": gcode}, source=str(prof))
    return {"dir": d, "cfg": cfg, "table": table, "profile": profile, "prof": prof, "steps": steps, "gcode": gcode,
            "rig": ["--config", str(cfg), "--table", str(table)]}
