import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))

#: The tiny study: three arm lengths, three platform edges, three mounting angles, a
#: 50 x 50 slider grid and short profiles (a 73 s run; tests/test_workflow.py).
TINY = {
    "slider_grid": {"heights": 50},
    "designs": {"arm_length": {"start": 0.9, "stop": 1.0, "step": 0.05},
                "platform_edge": {"start": 1.1, "stop": 1.2, "step": 0.05}},
    "ball_joint": {"mounting_angle_deg": {"start": 28, "stop": 32, "step": 2}},
    "rig": {"lookup_table": {"increments": 200}},
    "animation": {"fps": 1},  # real time still, ten times fewer frames to draw
    "profiles": {"validation": {"generator": "validation", "speed_deg_s": 20},
                 "boat": {"generator": "boat", "sea_state": 3, "duration_s": 20, "n": 32, "domain_m": 200},
                 # config.yaml's own boat file, 20 s of it: its export, animation, forces and twin
                 # run were most of the tiny study at 120 s
                 "boat_state4": {"duration_s": 20}},
    "refine": {"starts": 2, "max_evaluations": 30, "map_points": 5, "convergence_heights": [20, 30, 40],
               "convergence_top": 2, "polygon_members": 2, "polygon_candidates": 4},
    "tolerance": {"starts": 1, "max_evaluations": 8, "worst_case_evaluations": 4, "map_points": 3},
}


def copy_workflow(dest: Path) -> Path:
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    shutil.copytree(ROOT / "workflow", dest / "workflow")
    return dest


def snakemake(cwd, *args, check=True):
    run = subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True)
    if check and run.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}")
    return run


def planned_jobs(cwd, *args) -> dict[str, int]:
    """Rule -> job count of a dry run (Snakemake's 'Job stats' table)."""
    out = snakemake(cwd, "-n", "-j1", *args).stdout.splitlines()
    jobs, in_table = {}, False
    for line in out:
        parts = line.split()
        if parts[:2] == ["job", "count"]:
            in_table = True
        elif in_table and len(parts) == 2 and parts[1].isdigit():
            if parts[0] not in ("total", "all"):
                jobs[parts[0]] = int(parts[1])
        elif in_table and jobs and not parts:
            break
    return jobs


@dataclass(frozen=True)
class TinyStudy:
    """The directory of a tiny study's run, and the tables it made as they were right
    after the run (tests change configs in the directory later). ``tiny / "reports"``
    and ``cwd=tiny`` work as with the directory's path."""

    path: Path
    top6_csv: str
    study_csv: str

    def __truediv__(self, other) -> Path:
        return self.path / other

    def __fspath__(self) -> str:
        return str(self.path)


def run_tiny_study(work: Path) -> TinyStudy:
    """The whole tiny study (every target of the workflow) in ``work``, a fresh copy."""
    copy_workflow(work)
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    snakemake(work, "-j2", "--configfile", "tiny.yaml")
    return TinyStudy(work, (work / "reports" / "top6.csv").read_text(), (work / "reports" / "study.csv").read_text())


@pytest.fixture(scope="session")
def tiny(tmp_path_factory) -> TinyStudy:
    """One run of the tiny study for the whole suite (73 s): a test that changes its
    outputs takes a copy of the directory (``shutil.copytree(tiny.path, ...)``)."""
    return run_tiny_study(tmp_path_factory.mktemp("workflow"))

# A coarser lookup table than the rig's (0.0125 r instead of 0.005 r) keeps the suite
# fast; the exact queries do not depend on its resolution, only their warm start does.
SMALL_RIG_CONFIG = {"rig": {"lookup_table": {"increments": 400}}}


@pytest.fixture(scope="session")
def solver():
    """Inverse solver for the default rig on the coarse table."""
    from psr import lookup
    from psr.inverse import InverseSolver
    from psr.config import rig_from_config

    rig = rig_from_config(SMALL_RIG_CONFIG)
    return InverseSolver(rig, lookup.build(rig))


@pytest.fixture
def drawn(monkeypatch):
    """The figures psr.plotting's functions save, drawn at their own dpi, to inspect
    (every figure is written by psr.plotting.common.save_figure, this fixture's seam)."""
    from psr.plotting import common

    figures = []
    save = common.save_figure

    def keep(plt, fig, path):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        save(plt, fig, path)
        FigureCanvasAgg(fig)  # closing the figure left it without a canvas to draw on
        fig.canvas.draw()
        figures.append(fig)

    monkeypatch.setattr(common, "save_figure", keep)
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


@pytest.fixture(scope="session")
def tiny_study():
    """The default study on a 40 x 40 slider grid, a 3 x 3 design grid around the paper's
    Table III optimum and three mounting angles, with its sweep table: a real case that
    scores in milliseconds (test_refine, test_robust)."""
    import pandas as pd

    from psr import config
    from psr import study as st

    study = config.study_from_dict({
        "slider_grid": {"heights": 40},
        "designs": {"arm_length": {"start": 0.95, "stop": 1.0, "step": 0.025},
                    "platform_edge": {"start": 1.1, "stop": 1.15, "step": 0.025}},
        "ball_joint": {"mounting_angle_deg": {"start": 29, "stop": 31, "step": 1}},
    })
    table = pd.DataFrame([row for l in study.arm_lengths for row in st.sweep_rows(study, l)])
    return study, table
