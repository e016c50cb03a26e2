"""Every bad input is refused before work starts, in one line that names it (issue 12).

One table of cases over every subcommand and the workflow's dry run: each asserts the
exit status, exactly one line on stderr of the form ``psr <command>: ...`` naming the
key, option, file, line or column at fault, no traceback, and no file created or
changed. The CLI runs in-process (``psr.cli.main``); the dry runs are real Snakemake
runs, a few, with the rest of the config cases through the loader the Snakefile calls.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import os
import pkgutil
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import psr
from psr import config as psr_config
from psr import motion
from psr.cli import main

from conftest import SMALL_RIG_CONFIG

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))

GOOD_PROFILE = "t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 10:g},{k % 3},0,0\n" for k in range(20))
SHORT_IMU = "t_s,roll_deg,pitch_deg\n0,1,2\n0.1,1,2\n"
FAST_PROFILE = "# tick_hz: 10\nt_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 1000:g},0,0,0\n" for k in range(20))


@pytest.fixture(scope="module")
def shared(tmp_path_factory, solver):
    """A small-rig config and its lookup table, shared by every case (and checked unchanged)."""
    d = tmp_path_factory.mktemp("shared")
    (d / "small.yaml").write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    solver.table.save(d / "table.npz")
    (d / "good.profile.csv").write_text(GOOD_PROFILE)
    return d


def snapshot(*dirs) -> dict:
    out = {}
    for d in dirs:
        for root, subdirs, files in os.walk(d):
            for name in subdirs + files:
                p = Path(root) / name
                out[str(p)] = (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir",
                               p.stat().st_mtime_ns)
    return out


def config_text(**sections) -> str:
    cfg = {"rig": {"lookup_table": {"increments": 400}}}
    for key, value in sections.items():
        cfg[key] = value
    return yaml.safe_dump(cfg)


def rig(**keys) -> str:
    return config_text(rig={"lookup_table": {"increments": 400}, **keys})


# (id, argv, files to write first, exit status, what the one line must name)
# In argv: {cfg} the good small config, {table} its lookup table, {good} a good profile,
# {d} the case's own directory (the working directory); files are written to {d}.
INVERSE_WITH = ["inverse", "--roll", "0", "--pitch", "0", "--config", "{d}/bad.yaml"]
CONFIG_CASES = [
    ("tick-nan", rig(tick_hz=float("nan")), "rig.tick_hz: must be a finite number in (0, 1000], got nan"),
    ("tick-zero", rig(tick_hz=0), "rig.tick_hz"),
    ("tick-underscore", "rig:\n  tick_hz: 1_0\n", "rig.tick_hz: must be a finite number in (0, 1000], got '1_0'"),
    ("radius-nan", rig(rail_radius_m=float("nan")), "rig.rail_radius_m"),
    ("travel-per-rev-inf", rig(motors={"travel_per_rev_m": float("inf")}), "rig.motors.travel_per_rev_m"),
    ("travel-per-rev-huge", rig(motors={"travel_per_rev_m": 10000}), "rig.motors: 200 steps/rev"),
    ("eq16-nan", config_text(constraints={"eq16_threshold": float("nan")}), "constraints.eq16_threshold"),
    ("speed-nan", rig(limits={"speed_mps": float("nan")}), "rig.limits.speed_mps: must be a finite number > 0, got nan"),
    ("steps-per-tick-short", rig(limits={"steps_per_tick": 100}), "rig.limits.steps_per_tick"),
    ("margin-eats-travel", rig(rail_travel_m=[0.0, 0.1], home_height_m=0.05), "rig.limits.rail_margin_m"),
    ("heights-huge", config_text(slider_grid={"heights": 100000}), "slider_grid.heights: 100000 heights per slider would need"),
    ("increments-huge", rig(lookup_table={"increments": 1000000}), "rig.lookup_table.increments"),
    ("step-tiny", config_text(designs={"arm_length": {"start": 0.5, "stop": 1.5, "step": 1e-7}}),
     "designs.arm_length.step: 1e-07 gives 10,000,001 values"),
    ("range-reversed", config_text(designs={"platform_edge": {"start": 1.5, "stop": 0.5, "step": 0.1}}),
     "designs.platform_edge: stop"),
    ("travel-reversed", rig(rail_travel_m=[3.0, 0.0]), "rig.rail_travel_m"),
    ("no-home-pose", rig(arm_length_r=0.1), "rig.arm_length_r: the design l=0.1, d=1.15 has no home pose"),
    ("home-outside", rig(home_height_m=2.99), "rig.home_height_m: 2.99 m is outside"),
    ("sea-state-12", config_text(profiles={"b": {"generator": "boat", "sea_state": 12}}), "profiles.b.sea_state"),
    ("duration-long", config_text(profiles={"b": {"generator": "boat", "duration_s": 1e6}}), "profiles.b.duration_s"),
    ("modes-odd", config_text(profiles={"b": {"generator": "boat", "n": 33}}), "profiles.b.n"),
    ("seed-negative", config_text(profiles={"b": {"generator": "boat", "seed": -1}}), "profiles.b.seed"),
    ("hull-too-big", config_text(profiles={"b": {"generator": "boat", "length_m": 300, "domain_m": 200}}),
     "profiles.b.length_m"),
    ("speed-zero", config_text(profiles={"v": {"generator": "validation", "speed_deg_s": 0}}),
     "profiles.v.speed_deg_s"),
    ("import-no-source", config_text(profiles={"i": {"generator": "import"}}), "profiles.i: missing key 'source'"),
    ("typo-key", config_text(profiles={"b": {"generator": "boat", "sea_sate": 4}}), "did you mean 'sea_state'"),
    ("profile-evil-name", config_text(profiles={"../../evil": {"generator": "boat"}}), "'../../evil' is not a safe"),
    ("profile-newline-name", config_text(profiles={"evil\n": {"generator": "boat"}}), "is not a safe file name"),
    ("duplicate-rig", "rig:\n  tick_hz: 10\nrig:\n  tick_hz: 20\n", "line 3, column 1: not valid YAML: key 'rig' given twice"),
    ("yaml-syntax", "rig:\n  tick_hz: [10\n", "bad.yaml: line 3"),
    ("top-level-list", "- 1\n- 2\n", "the top level must be a mapping"),
    ("ranking-zero", config_text(ranking={"top": 0}), "ranking.top"),
    ("mounting-range", config_text(ball_joint={"mounting_angle_deg": {"start": 80, "stop": 100, "step": 5}}),
     "ball_joint.mounting_angle_deg"),
    ("polygon-bowtie", config_text(scoring_polygon=[[0, 0], [1, 1], [1, 0], [0, 1]]), "scoring_polygon"),
]

CASES = [
    *[(f"config-{name}", INVERSE_WITH, {"bad.yaml": text}, 1, expect) for name, text, expect in CONFIG_CASES],
    ("config-missing", ["inverse", "--roll", "0", "--pitch", "0", "--config", "{d}/nope.yaml"], {}, 1,
     "nope.yaml: cannot read the config"),
    ("config-binary", INVERSE_WITH, {"bad.yaml": b"\xff\xfe\x00rig"}, 1, "bad.yaml: not a text file"),
    ("config-bad-for-profile", ["profile", "validation", "--out", "{d}/o.csv", "--config", "{d}/bad.yaml"],
     {"bad.yaml": rig(tick_hz=float("inf"))}, 1, "rig.tick_hz"),
    ("config-bad-for-check", ["check", "{good}", "--config", "{d}/bad.yaml"],
     {"bad.yaml": rig(home_height_m=-1)}, 1, "rig.home_height_m"),
    ("config-bad-for-export", ["export", "{good}", "--out", "{d}/o.steps.csv", "--config", "{d}/bad.yaml"],
     {"bad.yaml": rig(rail_radius_m=float("nan"))}, 1, "rig.rail_radius_m"),
    # options: usage errors (exit 2), naming the option and its range
    ("inverse-roll-huge", ["inverse", "--roll", "1e308", "--pitch", "0", "--config", "{cfg}"], {}, 2,
     "argument --roll: must be a finite number in [-90, 90], got 1e+308"),
    ("inverse-pitch-nan", ["inverse", "--roll", "0", "--pitch", "nan", "--config", "{cfg}"], {}, 2, "--pitch"),
    ("inverse-heave-inf", ["inverse", "--roll", "0", "--pitch", "0", "--heave", "inf"], {}, 2, "--heave"),
    ("inverse-method", ["inverse", "--roll", "0", "--pitch", "0", "--method", "guess"], {}, 2, "--method"),
    ("validation-tick-negative", ["profile", "validation", "--tick-hz", "-10", "--out", "{d}/o.csv"], {}, 2,
     "argument --tick-hz: must be a finite number in (0, 1000], got -10"),
    ("boat-tick-zero", ["profile", "boat", "--tick-hz", "0", "--out", "{d}/o.csv"], {}, 2, "--tick-hz"),
    ("validation-speed-zero", ["profile", "validation", "--speed-deg-s", "0", "--out", "{d}/o.csv"], {}, 2,
     "--speed-deg-s"),
    ("boat-direction-nan", ["profile", "boat", "--direction", "nan", "--out", "{d}/o.csv"], {}, 2, "--direction"),
    ("boat-spread-nan", ["profile", "boat", "--spread", "nan", "--out", "{d}/o.csv"], {}, 2, "--spread"),
    ("boat-modes-huge", ["profile", "boat", "--n", "100000", "--out", "{d}/o.csv"], {}, 2, "--n: must be an even"),
    ("boat-duration-huge", ["profile", "boat", "--duration", "1e12", "--out", "{d}/o.csv"], {}, 2, "--duration"),
    ("boat-samples", ["profile", "boat", "--duration", "80000", "--tick-hz", "1000", "--out", "{d}/o.csv",
                      "--config", "{cfg}", "--table", "{table}"], {}, 2, "--duration: 80000 s at 1000 Hz"),
    ("boat-sea-state-12", ["profile", "boat", "--sea-state", "12", "--out", "{d}/o.csv"], {}, 2,
     "--sea-state: must be an integer in [0, 9]"),
    ("boat-sea-state-float", ["profile", "boat", "--sea-state", "4.5", "--out", "{d}/o.csv"], {}, 2, "--sea-state"),
    ("boat-seed-negative", ["profile", "boat", "--seed", "-1", "--out", "{d}/o.csv"], {}, 2, "--seed"),
    ("boat-hull-too-big", ["profile", "boat", "--length", "500", "--domain", "100", "--out", "{d}/o.csv",
                           "--config", "{cfg}", "--table", "{table}"], {}, 2, "--length"),
    ("boat-phillips-calm", ["profile", "boat", "--spectrum", "phillips", "--sea-state", "0", "--out", "{d}/o.csv",
                            "--config", "{cfg}", "--table", "{table}"], {}, 2, "--wind"),
    ("boat-long-crested-oblique", ["profile", "boat", "--long-crested", "--direction", "45", "--out", "{d}/o.csv",
                                   "--config", "{cfg}", "--table", "{table}"], {}, 2, "--direction"),
    ("workspace-n-3", ["workspace", "--l", "1", "--d", "1", "--n", "3"], {}, 2,
     "argument --n: must be an integer in [10, "),
    ("workspace-n-huge", ["workspace", "--l", "1", "--d", "1", "--n", "1000000"], {}, 2, "--n"),
    ("workspace-n-no-float", ["workspace", "--l", "1", "--d", "1", "--n", "9" * 400], {}, 2,
     "--n: must be an integer in [10, 2930], got an integer of 400 digits"),
    ("workspace-eq16-nan", ["workspace", "--l", "1", "--d", "1", "--eq16", "nan"], {}, 2, "--eq16"),
    ("workspace-polygon-nan", ["workspace", "--l", "1", "--d", "1", "--polygon", "0,0 1,nan 1,0"], {}, 2,
     "--polygon"),
    ("forward-l-nan", ["forward", "--l", "nan", "--d", "1", "--heights", "2", "2", "2"], {}, 2, "--l"),
    ("forward-l-underscore", ["forward", "--l", "1_0", "--d", "1", "--heights", "2", "2", "2"], {}, 2,
     "--l: must be a finite number in (0, 1000], got '1_0'"),
    ("forward-d-hex", ["forward", "--l", "1", "--d", "0x10", "--heights", "2", "2", "2"], {}, 2, "--d"),
    ("forward-heights-inf", ["forward", "--l", "1", "--d", "1", "--heights", "2", "2", "inf"], {}, 2, "--heights"),
    ("forward-gamma-100", ["forward", "--l", "1", "--d", "1", "--gamma", "100", "--heights", "2", "2", "2"], {}, 2,
     "--gamma"),
    ("forward-limit-90", ["forward", "--l", "1", "--d", "1", "--ball-joint-limit", "90", "--heights", "2", "2", "2"],
     {}, 2, "--ball-joint-limit"),
    ("forward-missing", ["forward", "--d", "1", "--heights", "2", "2", "2"], {}, 2, "required: --l"),
    ("unknown-command", ["bogus"], {}, 2, "invalid choice: 'bogus'"),
    ("compare-max-lag-inf", ["compare-imu", "--profile", "{good}", "--imu", "{good}", "--max-lag", "inf"], {}, 2,
     "argument --max-lag: must be a finite number in [0, 3600], got inf"),
    ("compare-max-lag-negative", ["compare-imu", "--profile", "{good}", "--imu", "{good}", "--max-lag", "-1"], {}, 2,
     "--max-lag"),
    # profile files: refused naming file, line and column (exit 1)
    ("import-fast", ["profile", "import", "{d}/fast.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                     "--table", "{table}"], {"fast.csv": FAST_PROFILE.replace("# tick_hz: 10\n", "")}, 1,
     "the profile is at 1000 Hz"),
    ("import-uneven", ["profile", "import", "{d}/u.csv", "--out", "{d}/o.csv", "--config", "{cfg}", "--table", "{table}"],
     {"u.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n0.1,0,0,0\n0.25,0,0,0\n0.3,0,0,0\n"}, 1,
     "u.csv, line 4, column 't_s': time 0.25 s is off the 10 Hz tick grid"),
    ("import-duplicate-column", ["profile", "import", "{d}/dup.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                                 "--table", "{table}"],
     {"dup.csv": "t_s,roll_deg,pitch_deg,heave_m,roll_deg\n0,0,0,0,5\n0.1,0,0,0,5\n"}, 1,
     "dup.csv, line 1, column 5: column name 'roll_deg' is given twice"),
    ("import-two-roll-columns", ["profile", "import", "{d}/two.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                                 "--table", "{table}"],
     {"two.csv": "t_s,roll_deg,pitch_deg,heave_m,roll_rad\n0,0,0,0,5\n0.1,0,0,0,5\n"}, 1, "both give roll"),
    ("import-underscore-number", ["profile", "import", "{d}/n.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                                  "--table", "{table}"],
     {"n.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n0.1,1_0,0,0\n"}, 1,
     "n.csv, line 3, column 'roll_deg': '1_0' is not a plain decimal number"),
    ("import-hex-number", ["profile", "import", "{d}/n.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                           "--table", "{table}"],
     {"n.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n0.1,0,0x10,0\n"}, 1, "line 3, column 'pitch_deg': '0x10'"),
    ("import-tick-header-list", ["profile", "import", "{d}/h.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                                 "--table", "{table}"],
     {"h.csv": "# tick_hz: [10]\n" + GOOD_PROFILE}, 1, "h.csv, line 1: header key 'tick_hz' must be a finite"),
    ("import-units-header", ["profile", "import", "{d}/h.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                             "--table", "{table}"],
     {"h.csv": "# units: 5\n" + GOOD_PROFILE}, 1, "line 1: header key 'units'"),
    ("import-header-twice", ["profile", "import", "{d}/h.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                             "--table", "{table}"],
     {"h.csv": "# seed: 1\n# seed: 2\n" + GOOD_PROFILE}, 1, "line 2: header key 'seed' is given twice"),
    ("import-span-huge", ["profile", "import", "{d}/s.csv", "--resample", "--out", "{d}/o.csv", "--config", "{cfg}",
                          "--table", "{table}"],
     {"s.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n1e6,0,0,0\n"}, 1, "samples; at most 1,000,000"),
    ("import-missing", ["profile", "import", "{d}/nope.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                        "--table", "{table}"], {}, 1, "nope.csv: cannot read"),
    ("import-directory", ["profile", "import", "{d}", "--out", "{d}/o.csv", "--config", "{cfg}", "--table", "{table}"],
     {}, 1, "it is a directory"),
    ("import-no-samples", ["profile", "import", "{d}/e.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                           "--table", "{table}"], {"e.csv": "t_s,roll_deg,pitch_deg,heave_m\n"}, 1, "e.csv: no samples"),
    ("import-no-heave", ["profile", "import", "{d}/e.csv", "--out", "{d}/o.csv", "--config", "{cfg}",
                         "--table", "{table}"], {"e.csv": "t_s,roll_deg,pitch_deg\n0,0,0\n"}, 1,
     "missing column for heave"),
    ("check-time-ignored", ["check", "{d}/fast.csv", "--config", "{cfg}", "--table", "{table}"],
     {"fast.csv": FAST_PROFILE}, 1, "fast.csv, line 4, column 't_s': time 0.001 s is off the 10 Hz tick grid"),
    ("export-time-ignored", ["export", "{d}/fast.csv", "--out", "{d}/o.steps.csv", "--config", "{cfg}",
                             "--table", "{table}"], {"fast.csv": FAST_PROFILE}, 1, "the profile is at 1000 Hz"),
    ("compare-short-log", ["compare-imu", "--profile", "{good}", "--imu", "{d}/imu.csv"], {"imu.csv": SHORT_IMU}, 1,
     "imu.csv: 2 samples are too few to align with a profile; at least 10"),
    ("compare-huge-span", ["compare-imu", "--profile", "{good}", "--imu", "{d}/imu.csv"],
     {"imu.csv": "t_s,roll_deg,pitch_deg\n" + "".join(f"{k * 8e5:g},{k % 2},0\n" for k in range(12))}, 1,
     "samples; at most 1,000,000"),
    ("compare-bad-profile", ["compare-imu", "--profile", "{d}/fast.csv", "--imu", "{good}"],
     {"fast.csv": FAST_PROFILE}, 1, "fast.csv, line 4, column 't_s'"),
]


def _fill(argv, d, shared):
    subs = {"{cfg}": str(shared / "small.yaml"), "{table}": str(shared / "table.npz"),
            "{good}": str(shared / "good.profile.csv"), "{d}": str(d)}
    out = []
    for a in argv:
        for k, v in subs.items():
            a = a.replace(k, v)
        out.append(a)
    return out


def refused(argv, capsys) -> tuple[int, str]:
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.err


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_refused_in_one_line(case, shared, tmp_path, capsys, monkeypatch):
    name, argv, files, status, expect = case
    for fname, content in files.items():
        (tmp_path / fname).write_bytes(content if isinstance(content, bytes) else content.encode())
    monkeypatch.chdir(tmp_path)  # default outputs (results/lookup_table.npz) would land here
    before = snapshot(tmp_path, shared)
    start = time.perf_counter()
    got, err = refused(_fill(argv, tmp_path, shared), capsys)
    elapsed = time.perf_counter() - start
    lines = err.splitlines()
    assert got == status, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    command = argv[0]
    assert lines[0].startswith(f"psr {command}: " if command != "bogus" else "psr: "), lines[0]
    assert expect in lines[0], lines[0]
    assert snapshot(tmp_path, shared) == before, "a file was created or changed"
    assert elapsed < 20, f"refused after {elapsed:.1f} s"


def test_the_table_is_long_enough():
    assert len(CASES) + len(MERGED_CASES) + len(DRY_RUNS) >= 60


# -- the handler ------------------------------------------------------------------------

def _error_classes():
    for info in pkgutil.iter_modules(psr.__path__):
        if info.name == "__main__":
            continue
        module = importlib.import_module(f"psr.{info.name}")
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, BaseException) and cls.__module__.startswith("psr"):
                yield cls


ERROR_CLASSES = sorted(set(_error_classes()), key=lambda c: f"{c.__module__}.{c.__name__}")


def _instance(cls):
    message = "boom: the message"
    params = list(inspect.signature(cls.__init__).parameters)
    if params[1:2] == ["signum"]:  # Interrupted(signum): SIGTERM
        import signal

        return cls(signal.SIGTERM)
    if params[1:2] == ["report"]:  # UnsafeProfile(report)
        from types import SimpleNamespace

        return cls(SimpleNamespace(failure_text=lambda: message))
    try:
        return cls(message)
    except TypeError:
        err = cls.__new__(cls)
        BaseException.__init__(err, message)
        return err


def test_every_error_class_is_known():
    names = {c.__name__ for c in ERROR_CLASSES}
    assert {"ConfigError", "ProfileError", "DesignError", "NoHomePose", "NoSolution", "WorkspaceError", "WaveError",
            "OutOfReach", "OutOfTable", "UnsafeProfile", "FileError", "UsageError", "Interrupted", "MotionFileError"} <= names


@pytest.mark.parametrize("cls", ERROR_CLASSES, ids=lambda c: c.__name__)
def test_every_error_class_is_caught_by_the_handler(cls, capsys, monkeypatch):
    import psr.cli

    def boom(args):
        raise _instance(cls)

    monkeypatch.setattr(psr.cli.kinematics, "run_forward", boom)
    status = main(["forward", "--l", "1", "--d", "1", "--heights", "2", "2", "2"])
    err = capsys.readouterr().err
    expected = {"UsageError": 2, "Interrupted": 143}.get(cls.__name__, 1)
    assert status == expected and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("psr forward: ")
    if cls.__name__ != "Interrupted":
        assert "boom: the message" in err


@pytest.mark.parametrize("exc, status, text", [
    (KeyboardInterrupt(), 130, "psr forward: interrupted: nothing written"),
    (MemoryError(), 1, "psr forward: out of memory"),
    (TypeError("unexpected"), 1, "internal error: TypeError: unexpected; run with --debug for the traceback"),
    (PermissionError(13, "Permission denied", "/x/y"), 1, "psr forward: /x/y: Permission denied"),
    (ValueError("two\nlines"), 1, "psr forward: two; lines"),
])
def test_handler_maps_exceptions(exc, status, text, capsys, monkeypatch):
    import psr.cli

    def boom(args):
        raise exc

    monkeypatch.setattr(psr.cli.kinematics, "run_forward", boom)
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2", "2", "2"]) == status
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and text in err, err


def test_debug_shows_the_traceback(capsys, monkeypatch):
    import psr.cli

    def boom(args):
        raise TypeError("unexpected")

    monkeypatch.setattr(psr.cli.kinematics, "run_forward", boom)
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2", "2", "2", "--debug"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and err.splitlines()[-1].startswith("psr forward: internal error: TypeError")


def test_sigterm_exits_143(capsys, monkeypatch):
    import signal

    import psr.cli

    def term(args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises before this ends
        return 0

    before = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(psr.cli.kinematics, "run_forward", term)
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2", "2", "2"]) == 143
    assert capsys.readouterr().err == "psr forward: interrupted: nothing written\n"
    assert signal.getsignal(signal.SIGTERM) is before  # restored


def test_help_still_works(capsys):
    assert main(["forward", "--help"]) == 0
    assert "--heights" in capsys.readouterr().out


# -- what stays accepted ----------------------------------------------------------------

def test_empty_workspace_is_reported_not_nan(capsys):
    assert main(["workspace", "--l", "1", "--d", "1", "--n", "10", "--eq16", "0.99", "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)  # strict JSON: no NaN
    assert out["area_deg2"] == 0 and out["roll_range_deg"] == [None, None]
    assert main(["workspace", "--l", "1", "--d", "1", "--n", "10", "--eq16", "0.99"]) == 0
    assert "none (no valid pose" in capsys.readouterr().out


def test_import_resample_opts_in(shared, tmp_path):
    src = tmp_path / "fast.csv"
    src.write_text(FAST_PROFILE.replace("# tick_hz: 10\n", "") + "0.1,0,0,0\n")
    with pytest.raises(motion.ProfileError, match="1000 Hz"):
        motion.import_profile(src, 10)
    p = motion.import_profile(src, 10, resample=True)
    assert len(p) == 2 and p.meta["resampled"] is True
    q = motion.import_profile(shared / "good.profile.csv", 10)  # on the tick grid: taken as it is
    np.testing.assert_allclose(q.t_s, np.arange(20) / 10)


def test_profile_without_header_takes_the_rate_of_its_times(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 50:g},0,0,0\n" for k in range(10)))
    assert motion.read_profile(path).tick_hz == pytest.approx(50)


def test_strict_yaml_numbers():
    doc = psr_config.parse_yaml("a: 1e-7\nb: 010\nc: 0x10\nd: 1_0\ne: yes\nf: .5\n")
    assert doc == {"a": 1e-7, "b": "010", "c": "0x10", "d": "1_0", "e": "yes", "f": 0.5}


# -- the workflow: the loader the Snakefile calls, and real dry runs ------------------

MERGED_CASES = [
    ("tick", {"rig": {"tick_hz": float("nan")}}, "rig.tick_hz"),
    ("evil", {"profiles": {"../../evil": {"generator": "boat"}}}, "'../../evil'"),
    ("sea-state", {"profiles": {"b": {"generator": "boat", "sea_state": 12}}}, "profiles.b.sea_state"),
    ("travel", {"rig": {"rail_travel_m": [3.0, 0.0]}}, "rig.rail_travel_m"),
    ("home", {"rig": {"home_height_m": 2.99}}, "rig.home_height_m"),
    ("no-home", {"rig": {"arm_length_r": 0.1}}, "rig.arm_length_r"),
    ("step", {"designs": {"arm_length": {"start": 0.5, "stop": 1.5, "step": 1e-7}}}, "designs.arm_length.step"),
    ("steps", {"rig": {"motors": {"travel_per_rev_m": 10000}}}, "rig.motors"),
]


@pytest.mark.parametrize("case", MERGED_CASES, ids=[c[0] for c in MERGED_CASES])
def test_workflow_loader_names_the_file_that_set_the_key(case, tmp_path):
    name, override, key = case
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    start = time.perf_counter()
    with pytest.raises(psr_config.ConfigError) as err:
        psr_config.load_merged([ROOT / "config.yaml", bad])
    assert time.perf_counter() - start < 5
    assert str(err.value).startswith(f"{bad}: ") and key in str(err.value) and "\n" not in str(err.value)


def test_workflow_loader_merges_as_snakemake_does(tmp_path):
    extra = tmp_path / "extra.yaml"
    extra.write_text("rig:\n  tick_hz: 20\n")
    cfg = psr_config.load_merged([ROOT / "config.yaml", extra], {"ranking": {"top": 3}})
    assert cfg["rig"]["tick_hz"] == 20 and cfg["rig"]["rail_radius_m"] == 0.40 and cfg["ranking"]["top"] == 3
    assert cfg == psr_config.validate(dict(yaml.safe_load((ROOT / "config.yaml").read_text()),
                                           rig=dict(yaml.safe_load((ROOT / "config.yaml").read_text())["rig"],
                                                    tick_hz=20), ranking={"top": 3}))


def test_import_source_checked_before_any_job(tmp_path):
    src = tmp_path / "fast.csv"
    src.write_text(FAST_PROFILE.replace("# tick_hz: 10\n", ""))
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"profiles": {"mine": {"generator": "import", "source": str(src)}}}))
    with pytest.raises(psr_config.ConfigError, match=r"bad\.yaml: profiles\.mine\.source: .*1000 Hz"):
        psr_config.load_merged([ROOT / "config.yaml", bad])
    bad.write_text(yaml.safe_dump({"profiles": {"mine": {"generator": "import", "source": str(src),
                                                         "resample": True}}}))
    psr_config.load_merged([ROOT / "config.yaml", bad])


DRY_RUNS = [
    ("nan-tick", "rig:\n  tick_hz: .nan\n", "rig.tick_hz: must be a finite number in (0, 1000], got nan"),
    ("evil-name", "profiles:\n  ../../evil: {generator: boat}\n", "profiles: name '../../evil' is not a safe"),
    ("second-rig", "rig: {tick_hz: 10}\nrig: {tick_hz: 20}\n", "key 'rig' given twice"),
]


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory):
    dest = tmp_path_factory.mktemp("workflow")
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    shutil.copytree(ROOT / "workflow", dest / "workflow")
    return dest


@pytest.mark.parametrize("case", DRY_RUNS, ids=[c[0] for c in DRY_RUNS])
def test_dry_run_of_a_bad_config_fails_in_one_line(case, workflow_copy):
    name, text, expect = case
    bad = workflow_copy / f"{name}.yaml"
    bad.write_text(text)
    before = snapshot(workflow_copy)
    start = time.perf_counter()
    run = subprocess.run([SNAKEMAKE, "-n", "--configfile", bad.name], cwd=workflow_copy, capture_output=True,
                         text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert time.perf_counter() - start < 30
    assert run.returncode == 1, run.stdout + run.stderr
    lines = [line for line in run.stderr.splitlines() if line.startswith("psr: ")]
    assert len(lines) == 1 and expect in lines[0] and str(bad) in lines[0], run.stderr
    assert "Traceback" not in run.stderr and 'File "' not in run.stderr
    assert snapshot(workflow_copy) == before


@pytest.mark.parametrize("field, value, key", [
    ("r_m", float("nan"), "rig.rail_radius_m"),
    ("tick_hz", 0.0, "rig.tick_hz"),
    pytest.param("tick_hz", 10**400, "rig.tick_hz", id="tick_hz-no-float-holds"),  # a RigError, not OverflowError
    ("steps_per_m", float("inf"), "rig.motors"),
    pytest.param("travel_m", (0.0, 10**400), "rig.rail_travel_m", id="travel_m-no-float-holds"),
    ("travel_m", (3.0, 0.0), "rig.rail_travel_m"),
    ("home_height_m", 5.0, "rig.home_height_m"),
    ("direction", (1, 0, 1), "rig.motors.direction"),
])
def test_a_rig_built_in_code_is_held_to_the_config_rules(field, value, key):
    """A Rig built in code names its own field; the config layer names the key that set it."""
    from dataclasses import replace

    from psr.config import rig_from_config
    from psr.rig import CONFIG_KEYS, RigError

    good = rig_from_config(SMALL_RIG_CONFIG)
    with pytest.raises(RigError, match=rf"Rig\.{field}: "):
        replace(good, **{field: value})
    assert CONFIG_KEYS[field] == key
