"""Long runs: checking a long motion file in bounded memory and linear time, with the
results of the whole file at once; generators that refuse a run of minutes before it
starts (docs/export.md, "Long files"; docs/motion.md, "Bounds")."""

import hashlib
import importlib
import re
import time
import tracemalloc

import numpy as np
import pytest
import yaml

from psr import export, motion, motionfile, safety
from psr.cli import main
from psr.profile import ProfileError

from conftest import SMALL_RIG_CONFIG

fw = importlib.import_module("psr.forward")  # the module: psr.forward is also its function


@pytest.fixture(scope="module")
def exported(solver, tmp_path_factory):
    """A config, an ordinary export (steps and G-code) of a 30-second sea, and its positions."""
    d = tmp_path_factory.mktemp("long")
    cfg = d / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    table = d / "table.npz"
    solver.table.save(table)
    profile = motion.boat_profile(sea_state=4, duration_s=30, seed=2, n=32, domain_m=200)
    prof = d / "p.profile.csv"
    motion.write_profile(profile, prof)
    steps, gcode = d / "p.steps.csv", d / "p.gcode"
    traj, report = export.export(solver, profile, {"steps": steps, "gcode": gcode}, source=str(prof))
    assert report.ok
    return {"dir": d, "cfg": cfg, "table": table, "prof": prof, "steps": steps, "gcode": gcode, "pos": traj.pos,
            "header": motionfile.read(steps).header}


def long_file(exported, ticks, path):
    """A valid steps file of about ``ticks`` ticks: the export's whole cycles (each ends
    at home, at rest) one after another, as psr writes it."""
    pos = exported["pos"]
    cycles = max(1, round((ticks - 1) / (len(pos) - 1)))
    body = np.concatenate([np.tile(pos[:-1], (cycles, 1)), np.zeros((1, 3), np.int64)])
    header = {k: v for k, v in exported["header"].items() if k != "format"}
    header["ticks"] = len(body)
    rig = motionfile.rig_from_header(exported["header"])
    path.write_text(motionfile.steps_text(rig, body, header))
    return path, body


# -- the same results as before: the reader, the follow, the checks ------------------------

def reference_read(path):
    """The steps reader as it was (one line and one cell at a time): the positions."""
    lines = path.read_text()[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    pos = []
    for line in lines[k + 1:]:
        cells = line.split(",")
        assert len(cells) == 8 and re.fullmatch(r"(0|[1-9][0-9]{0,9})\.[0-9]{4,6}", cells[1])
        assert all(re.fullmatch(r"0|-?[1-9][0-9]{0,14}", c) for i, c in enumerate(cells) if i != 1)
        pos.append([int(c) for c in cells[5:]])
    return np.array(pos, np.int64)


def reference_follow(design, heights_r):
    """forward.follow as it was: one solve_points call per tick."""
    n = len(heights_r)
    x, ok = np.empty((n, 9)), np.ones(n, bool)
    x[0] = fw.forward(design, heights_r[0]).corners.ravel()
    sign = fw.home_sign(design, heights_r[0])
    for k in range(1, n):
        guess = fw.rigid_lift(x[k - 1], heights_r[k].mean() - heights_r[k - 1].mean())
        sol = fw.solve_points(design, heights_r[k][None], guess[None])
        if sol.converged[0] and sol.det_sign[0] == sign \
                and np.max(np.abs(sol.corners[0].ravel() - guess)) < fw.BRANCH_JUMP_R:
            x[k] = sol.corners[0].ravel()
        else:
            ok[k] = False
            try:
                x[k] = fw.forward(design, heights_r[k]).corners.ravel()
            except ValueError:
                x[k] = x[k - 1]
    return x, ok


def test_the_compiled_follow_is_the_per_tick_follow(solver, exported):
    rig = solver.rig
    heights_r = (rig.home_height_m + exported["pos"] / rig.steps_per_m) / rig.r_m
    # stretched, the path leaves the branch at some ticks and comes back at others
    stretched = heights_r[:400] * np.array([1.0, 1.3, 0.8])
    for h in (heights_r, stretched):
        got, ok = fw.follow(rig.design, h)
        want, ok_want = reference_follow(rig.design, h)
        # the same Newton from the same guess with the same acceptance: the same corners
        np.testing.assert_array_equal(ok, ok_want)
        np.testing.assert_array_equal(got, want)
    assert not ok.all() and ok.sum() > 10  # the stretched path exercised both ways


def unsafe_positions(pos):
    """The export's positions made to fail several checks: stretched, with spikes."""
    bad = np.rint(pos * np.array([1.0, 1.8, 1.2])).astype(np.int64)
    bad[len(bad) // 3] += 900
    bad[len(bad) // 2, 1] -= 2500
    bad[-1] = 0
    return bad


@pytest.mark.parametrize("which", ["safe", "unsafe"])
def test_block_by_block_checks_are_the_whole_file_checks(solver, exported, which):
    rig = solver.rig
    pos = exported["pos"] if which == "safe" else unsafe_positions(exported["pos"])
    whole, pose, branch = safety.check_commanded(rig, safety.Commanded.from_positions(rig, pos), block=len(pos))
    assert whole.ok == (which == "safe") and len(whole.checks) == 13  # 10, and yaw, surge, sway
    for block in (97, 256):  # block edges inside the smoothed derivatives' and the spike check's reach
        for report, pose_b, branch_b in (
                safety.check_commanded(rig, safety.Commanded.from_positions(rig, pos), block=block),
                safety.check_positions(rig, pos, block=block)):
            assert report.text() == whole.text()
            np.testing.assert_array_equal(branch_b, branch)
            for key in pose:
                np.testing.assert_array_equal(pose_b[key], pose[key])


def test_an_ordinary_export_checks_and_replays_as_before(exported, capsys):
    """``psr check`` and ``psr replay`` of a normal export: the report of the whole file
    at once, from the positions read one cell at a time."""
    path, cfg = exported["steps"], exported["cfg"]
    pos = reference_read(path)
    np.testing.assert_array_equal(motionfile.read(path).pos, pos)
    v = motionfile.verify(path, motionfile.rig_from_header(exported["header"]))
    rig = v.rig
    whole, pose, _ = safety.check_commanded(rig, safety.Commanded.from_positions(rig, pos), block=len(pos))
    assert [c.summary for c in v.report.checks[1:]] == [c.summary for c in whole.checks]
    assert main(["check", str(path), "--config", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert out.strip().endswith("safe: 14 of 14 checks pass")  # yaw, surge and sway among them
    for c in whole.checks:
        assert f"PASS  {c.name:16s} {c.summary}" in out
    assert main(["replay", str(path), "--config", str(cfg), "--profile", str(exported["prof"])]) == 0
    out = capsys.readouterr().out
    a, b = v.file.header["lead_in_ticks"], len(pos) - v.file.header["lead_out_ticks"]
    profile = motion.read_profile(exported["prof"])
    err = np.hypot(pose["roll_deg"][a:b] - profile.roll_deg, pose["pitch_deg"][a:b] - profile.pitch_deg)
    assert f"roll-pitch error max {np.max(err):.4f} deg" in out


CELLS = ["0", "-0", "00", "07", "-5", "5-", "--5", "+5", "1.5", "", " 1", "123456789012345", "1234567890123456",
         "-123456789012345", "1e3", "0x1"]
TIMES = ["0.0000", "0.000000", "00.0000", "1.000", "1.0000000", "1234567890.0000", "12345678901.0000", ".0000",
         "-0.1000", "0.10-00", "1.00.00", "1,0000", "01.0000", "0.1e00"]


@pytest.mark.parametrize("column,cell", [(3, c) for c in CELLS] + [(1, c) for c in TIMES])
def test_the_block_reader_holds_every_cell_to_the_per_cell_rules(exported, tmp_path, column, cell):
    """A cell the reader's rules refuse raises the per-cell error naming its line and
    column, wherever it is; one they accept is read (then the sums and times decide)."""
    text = exported["steps"].read_text()
    lines = text[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("tick,")) + 3
    cells = lines[k].split(",")
    cells[column] = cell
    lines[k] = ",".join(cells)
    rest = [line for line in lines if not line.startswith("# sha256:")]
    at = next(i for i, line in enumerate(lines) if line.startswith("# sha256:"))
    digest = hashlib.sha256("".join(line + "\n" for line in rest).encode()).hexdigest()
    path = tmp_path / "x.steps.csv"
    path.write_text("\n".join(rest[:at] + [f"# sha256: {digest}"] + rest[at:]) + "\n")
    try:
        motionfile.steps.steps_line(path, k + 1, lines[k])
        expected = None
    except motionfile.MotionFileError as err:
        expected = str(err)
    with pytest.raises(motionfile.MotionFileError) as err:
        motionfile.read(path)  # an accepted cell changes a tick: a later rule refuses it
    if expected is not None:
        assert str(err.value) == expected
    else:
        assert "cells" not in str(err.value) and "is not a" not in str(err.value)


# -- bounded memory, linear time -----------------------------------------------------------

def test_a_long_file_is_checked_in_bounded_memory(exported, tmp_path, monkeypatch):
    """With small blocks, checking 5 times the ticks takes less than 5 times the memory."""
    monkeypatch.setattr(safety, "BLOCK", 2048)
    monkeypatch.setattr(safety, "POSE_ALL_TICKS", 2048)
    monkeypatch.setattr(motionfile.steps, "BLOCK", 2048)
    rig = motionfile.rig_from_header(exported["header"])
    peaks = {}
    for ticks in (10_000, 50_000):
        path, body = long_file(exported, ticks, tmp_path / f"long{ticks}.steps.csv")
        tracemalloc.start()
        v = motionfile.verify(path, rig)
        peaks[ticks] = tracemalloc.get_traced_memory()[1] / len(body)
        tracemalloc.stop()
        assert v.ok and len(v.pose["roll_deg"]) == len(body)
    # bytes a tick fall with the ticks: the blocks' memory is fixed (peaks traced, not timed:
    # the same on every run); what grows is the file's text and bytes, the positions and
    # the poses kept for a replay, about 250 bytes a tick (the whole-file check: over 1,000)
    assert peaks[50_000] < 0.9 * peaks[10_000]
    assert peaks[50_000] < 400


def test_a_long_file_is_checked_in_linear_time(exported, tmp_path):
    """50,000 ticks (an hour and a half at 10 Hz) in seconds; loosely linear."""
    rig = motionfile.rig_from_header(exported["header"])
    times = {}
    for ticks in (5_000, 50_000):
        path, body = long_file(exported, ticks, tmp_path / f"t{ticks}.steps.csv")
        t = time.process_time()
        assert motionfile.verify(path, rig).ok
        times[ticks] = (time.process_time() - t) / len(body)
    assert times[50_000] < 3 * times[5_000]  # per tick: no worse than linear (the old follow was 40x this)
    assert times[50_000] * 1e6 < 40  # us a tick of CPU (4.6 now, 137 before, at 48,329 ticks)


# -- generators refuse a run of minutes before it starts -----------------------------------

def test_a_day_long_sea_is_refused_before_it_starts(exported, capsys):
    t = time.perf_counter()
    code = main(["profile", "boat", "--duration", "86400", "--out", str(exported["dir"] / "sea.csv"),
                 "--config", str(exported["cfg"]), "--table", str(exported["table"])])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and time.perf_counter() - t < 10
    assert err.startswith("psr profile: argument --duration: 86400 s at 10 Hz on 128 x 128 wave modes is 864,001 samples, about ")
    assert "at most 30 s" in err and not (exported["dir"] / "sea.csv").exists()


def test_a_long_resample_is_refused_before_it_starts(exported, capsys, monkeypatch):
    # the run bound at the old (Python series) estimate: at today's, a plan of 1,000,000
    # samples (MAX_PROFILE_SAMPLES, the cap before it) is within the bound
    monkeypatch.setattr("psr.profile.PLAN_S_PER_SAMPLE", 1e-3)
    two = exported["dir"] / "two.csv"
    two.write_text("t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n99999.9,1,0,0\n")
    code = main(["profile", "import", str(two), "--resample", "--out", str(exported["dir"] / "o.csv"),
                 "--config", str(exported["cfg"]), "--table", str(exported["table"])])
    err = capsys.readouterr().err.strip()
    assert code == 1 and "\n" not in err
    assert "1,000,000 samples, about 17 min to fit to the rig" in err and "resample a shorter span" in err


def test_a_slow_validation_path_is_refused_naming_the_speed(solver, monkeypatch):
    monkeypatch.setattr(motion, "PLAN_S_PER_SAMPLE", 1e-3)  # the old estimate (as above)
    path = motion.validation_path  # the path alone: the workspace is the rig's
    from shapely.geometry import Polygon

    square = Polygon([(-30, -30), (30, -30), (30, 30), (-30, 30)])
    assert len(path(square, speed_deg_s=5.0)) > 100
    with pytest.raises(ProfileError, match=r"--speed-deg-s\) at least [0-9.]+$") as err:
        path(square, speed_deg_s=0.1)
    at_least = float(str(err.value).rsplit(" ", 1)[1])
    assert len(path(square, speed_deg_s=at_least)) <= motion.MAX_RUN_S / motion.PLAN_S_PER_SAMPLE


def test_the_plan_refuses_a_profile_of_minutes(solver):
    n = int(motion.MAX_RUN_S / motion.PLAN_S_PER_SAMPLE) + 1
    t = np.arange(n) / 10
    profile = motion.Profile(t, np.zeros(n), np.zeros(n), np.zeros(n), {"tick_hz": 10.0})
    with pytest.raises(ProfileError, match=f"the profile is {n:,} samples, about 30 s to plan and check"):
        export.plan(solver, profile)


@pytest.mark.parametrize("tick_hz", [10.0, 7.3, 1000.0])
def test_the_steps_writer_writes_what_it_wrote_before(exported, tick_hz):
    """The body from Python numbers (fast) is the body formatted from numpy's, line for line."""
    from dataclasses import replace

    rig = replace(motionfile.rig_from_header(exported["header"]), tick_hz=tick_hz)
    rng = np.random.default_rng(3)
    pos = np.concatenate([[[0, 0, 0]], rng.integers(-10**14, 10**14, size=(500, 3)), [[0, 0, 0]]])
    steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    want = [f"{k},{k / rig.tick_hz:.6f}," + ",".join(str(int(v)) for v in steps[k]) + ","
            + ",".join(str(int(v)) for v in pos[k]) for k in range(len(pos))]
    header = {k: v for k, v in exported["header"].items() if k != "format"}
    got = motionfile.steps_text(rig, pos, header)[:-1].split("\n")
    assert got[-len(pos):] == want


def test_fitting_by_scale_refuses_ten_plans_of_minutes(solver, monkeypatch):
    """A profile the rig cannot run, long enough that ten more plans would take minutes."""
    n = int(motion.MAX_RUN_S / motion.PLAN_S_PER_SAMPLE / 10) + 1
    t = np.arange(n) / 10
    profile = motion.Profile(t, 60 * np.sin(t), np.zeros(n), np.zeros(n), {"tick_hz": 10.0})
    planned = []
    plan = export.plan
    monkeypatch.setattr(export, "plan", lambda *a, **k: planned.append(1) or plan(*a, **k))
    with pytest.raises(ProfileError, match=rf"scaling the profile to fit is {10 * n:,} samples, .*10 plans of {n:,}"):
        export.fit_to_rig(solver, profile, scale=True)
    assert len(planned) == 1  # the first plan only


def test_a_config_with_an_hour_of_sea_is_refused_when_loaded(tmp_path):
    import psr.config

    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump({"profiles": {"b": {"generator": "boat", "duration_s": 3600}}}))
    with pytest.raises(psr.config.ConfigError, match=r"profiles\.b\.duration_s: 3600 s at 10 Hz on 128 x 128 wave modes is 36,001 samples"):
        psr.config.load(cfg)
    cfg.write_text(yaml.safe_dump({"profiles": {"b": {"generator": "boat", "duration_s": 1200}}}))
    psr.config.load(cfg)  # 20 minutes of sea are within the bound


@pytest.mark.parametrize("command", ["check", "export"])
def test_check_and_export_name_a_profile_of_minutes(exported, capsys, monkeypatch, command):
    # the old estimate (as above): today's bound is past the profile's cap of samples
    monkeypatch.setattr("psr.profile.PLAN_S_PER_SAMPLE", 1e-3)
    monkeypatch.setattr(export, "PLAN_S_PER_SAMPLE", 1e-3)
    n = int(motion.MAX_RUN_S / 1e-3) + 1
    t = np.arange(n) / 10
    big = exported["dir"] / "big.profile.csv"
    motion.write_profile(motion.Profile(t, np.zeros(n), np.zeros(n), np.zeros(n), {"tick_hz": 10.0}), big)
    out = ["--out", str(exported["dir"] / "big.steps.csv")] if command == "export" else []
    code = main([command, str(big), *out, "--config", str(exported["cfg"]), "--table", str(exported["table"])])
    err = capsys.readouterr().err.strip()
    assert code == 1 and "\n" not in err
    assert err.startswith(f"psr {command}: {big}: the profile is 30,001 samples, about 30 s to plan and check")


# -- planning in linear time: the compiled series inverse ----------------------------------

inv = importlib.import_module("psr.inverse")


def both_paths(solver, profile, monkeypatch):
    """The plan of ``profile`` by the compiled series Newton and by the Python loop."""
    out = {}
    for compiled in (True, False):
        monkeypatch.setattr(inv.SeriesPath, "use_compiled", compiled)
        out[compiled] = export.plan(solver, profile)
    return out[True], out[False]


def sea_then_tour(exported):
    """The test export's sea, then a slow tour of the workspace's middle (roll and pitch
    out to 10 deg and back, heave 10 cm): the motions the workflow's profiles make."""
    sea = motion.read_profile(exported["prof"])
    n = 600
    s = np.sin(np.linspace(0, np.pi, n)) ** 2
    a = np.linspace(0, 4 * np.pi, n)
    roll = np.concatenate([sea.roll_deg, sea.roll_deg[-1] * (1 - s) + 10 * s * np.cos(a)])
    pitch = np.concatenate([sea.pitch_deg, sea.pitch_deg[-1] * (1 - s) + 10 * s * np.sin(a)])
    heave = np.concatenate([sea.heave_m, sea.heave_m[-1] * (1 - s) + 0.1 * s])
    return motion.Profile(np.arange(len(roll)) / 10, roll, pitch, heave, {"tick_hz": 10.0})


def test_the_compiled_series_inverse_is_the_python_series(solver, exported, monkeypatch):
    """The same heights to rounding and the same steps file byte for byte."""
    profile = sea_then_tour(exported)
    monkeypatch.setattr(inv.SeriesPath, "BLOCK", 97)  # calls of 97 samples: their joins tested too
    (ta, ra), (tb, rb) = both_paths(solver, profile, monkeypatch)
    assert ra.ok and rb.ok
    # the 12 x 12 LU rounds differently from LAPACK's, and Newton stops once the residual is
    # below 1e-13 (units of r): the two may stop a step apart, within 1e-13 r of the root
    # (1e-12 m is a hundred-millionth of a motor step)
    assert np.max(np.abs(ta.target_m - tb.target_m)) <= 1e-12
    assert np.array_equal(ta.pos, tb.pos)
    text = [export.texts(solver, t, r, ("steps", "gcode"), "p") for t, r in ((ta, ra), (tb, rb))]
    assert text[0] == text[1]
    assert ra.checks == rb.checks  # every figure the report prints and --json gives


def test_the_compiled_series_inverse_is_used(solver, exported, monkeypatch):
    """The compiled path takes no Python Newton step (it is not the Python loop in disguise)."""
    calls = []
    newton = inv.PoseProblem.newton
    monkeypatch.setattr(inv.PoseProblem, "newton", lambda *a, **k: calls.append(1) or newton(*a, **k))
    monkeypatch.setattr(inv.SeriesPath, "use_compiled", True)
    profile = sea_then_tour(exported)
    assert export.plan(solver, profile)[1].ok
    assert calls == []
    monkeypatch.setattr(inv.SeriesPath, "use_compiled", False)
    assert export.plan(solver, profile)[1].ok
    assert len(calls) >= len(profile) - 1  # one a sample after the first


@pytest.mark.parametrize("where", ["jump", "unreachable", "nan"])
def test_the_compiled_series_inverse_falls_back_as_the_python_one(solver, monkeypatch, where):
    """Where Newton does not reach a sample (a jump of 8 deg in a tick: IPOPT reaches it),
    where no solver can (60 deg of roll) and at a sample that is not a number, both paths
    do the same: the same heights, or the same refusal naming the sample."""
    n = 200
    roll = 5 * np.sin(np.arange(n) / 20)
    roll[120:] += {"jump": 8.0, "unreachable": 60.0, "nan": np.nan}[where]
    roll[121:] = roll[120] if where != "nan" else roll[121:]
    z = np.zeros(n)
    results = {}
    for compiled in (True, False):
        monkeypatch.setattr(inv.SeriesPath, "use_compiled", compiled)
        try:
            results[compiled] = solver.series_heights_m(roll, z, z)
        except inv.OutOfReach as err:
            results[compiled] = (str(err), err.sample)
    if where == "jump":
        assert np.max(np.abs(results[True] - results[False])) <= 1e-12  # as above
    else:
        assert results[True] == results[False] and results[True][1] == 120


def test_a_long_profile_is_planned_in_linear_time(solver, exported):
    """20,000 samples (33 minutes at 10 Hz) planned at the compiled series' cost."""
    base = sea_then_tour(exported)
    reps = 20_000 // len(base) + 1
    # each copy of the tour ends near where the sea starts: joined by a lead of 60 samples
    cycle = []
    for name in ("roll_deg", "pitch_deg", "heave_m"):
        v = getattr(base, name)
        cycle.append(np.concatenate([v, v[-1] + (v[0] - v[-1]) * np.sin(np.linspace(0, np.pi / 2, 60)) ** 2]))
    cols = [np.tile(c, reps)[:20_000] for c in cycle]
    profile = motion.Profile(np.arange(20_000) / 10, *cols, {"tick_hz": 10.0})
    t = time.process_time()
    traj, report = export.plan(solver, profile)
    per_sample = (time.process_time() - t) / len(profile)
    assert traj is not None and report.checks[0].ok
    # CPU a sample: 8-11 us measured (the run bound takes 20), 650-900 us by the Python series;
    # the bound here leaves room for a loaded machine and still fails the old path
    assert per_sample < 100e-6


@pytest.mark.parametrize("steps_per_m", [8000.0, 8000.0 * 3.7, 200.0])
def test_the_gcode_writer_writes_what_it_wrote_before(exported, steps_per_m):
    """The moves from every tick at once are the moves of the per-tick loop (its numpy
    norm a tick), line for line, waits included."""
    from dataclasses import replace

    rig = replace(motionfile.rig_from_header(exported["header"]), steps_per_m=steps_per_m)
    rng = np.random.default_rng(5)
    pos = np.cumsum(rng.integers(-30, 31, size=(3000, 3)) * (rng.random((3000, 1)) < 0.9), axis=0)
    pos = np.concatenate([[[0, 0, 0]], pos, [[0, 0, 0]]])
    per_mm, dt_ms = rig.steps_per_m / 1000, motionfile.gcode_tick_ms(rig.tick_hz)
    mm = pos / per_mm
    want = []
    for k in range(1, len(mm)):
        dist = float(np.linalg.norm(mm[k] - mm[k - 1]))
        want.append(f"G4 P{dt_ms}" if dist == 0 else
                    f"G1 X{mm[k, 0]:.6f} Y{mm[k, 1]:.6f} Z{mm[k, 2]:.6f} F{dist / (dt_ms / 1000.0) * 60:.6f}")
    header = {k: v for k, v in exported["header"].items() if k != "format"}
    got = motionfile.gcode_text(rig, pos, header)[:-1].split("\n")
    assert got[-len(want):] == want and sum(w.startswith("G4") for w in want) > 100


def _rehash(text: str) -> str:
    """The G-code's text with its sha256 line recomputed (as tests/test_hostile_export.py's rehash)."""
    lines = text[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("; sha256:"))
    rest = lines[:k] + lines[k + 1:]
    digest = hashlib.sha256("".join(line + "\n" for line in rest).encode()).hexdigest()
    return "\n".join(rest[:k] + [f"; sha256: {digest}"] + rest[k:]) + "\n"


def _edit_move(text, n, edit):
    """The text with the n-th G1 line edited by ``edit`` (line -> line)."""
    lines = text.split("\n")
    k = [i for i, line in enumerate(lines) if line.startswith("G1 ")][n]
    lines[k] = edit(lines[k])
    return _rehash("\n".join(lines))


GCODE_EDITS = {
    "as written": lambda t: t,
    "between steps": lambda t: _edit_move(t, 40, lambda s: "G1 X" + f"{float(s.split()[1][1:]) + 0.01:.6f} "
                                          + " ".join(s.split()[2:])),
    "a tick too slow": lambda t: _edit_move(t, 41, lambda s: s.rsplit("F", 1)[0] + f"F{float(s.rsplit('F', 1)[1]) * 0.9999:.6f}"),
    "timing at its tolerance": lambda t: _edit_move(t, 42, lambda s: s.rsplit("F", 1)[0]
                                                    + f"F{float(s.rsplit('F', 1)[1]) * (1 - 1.9e-6):.6f}"),
    "no feed": lambda t: _edit_move(t, 43, lambda s: s.rsplit("F", 1)[0] + "F0"),
    "negative feed": lambda t: _edit_move(t, 44, lambda s: s.rsplit("F", 1)[0] + "F-100"),
    "leading zero": lambda t: _edit_move(t, 45, lambda s: s.replace(" Z", " Z0", 1) if " Z-" not in s else s.replace(" Z-", " Z-0", 1)),
    "a comment": lambda t: _edit_move(t, 46, lambda s: s + " ; hello"),
    "a trailing space": lambda t: _edit_move(t, 47, lambda s: s + " "),
    "a tab": lambda t: _edit_move(t, 48, lambda s: s.replace(" ", "\t", 1)),
    "words swapped": lambda t: _edit_move(t, 49, lambda s: s.replace(" X", " Q", 1)),
    "repeated": lambda t: _edit_move(t, 50, lambda s: s + "\n" + s),
    "an exponent": lambda t: _edit_move(t, 51, lambda s: s.rsplit("F", 1)[0] + "F1e3"),
    "a blank line": lambda t: _edit_move(t, 52, lambda s: s + "\n"),
    "a long line": lambda t: _edit_move(t, 53, lambda s: s.replace(" F", "0" * 60 + " F", 1)),
}


#: the edits the line-by-line reader refuses (the others it reads: comments, blank lines,
#: a trailing space and a timing inside its tolerance are G-code it reads as psr's)
REFUSED = {"between steps", "a tick too slow", "no feed", "negative feed", "leading zero", "a tab", "words swapped",
           "repeated", "an exponent", "a long line"}


@pytest.mark.parametrize("edit", list(GCODE_EDITS))
def test_the_gcode_reader_reads_moves_at_once_as_line_by_line(exported, tmp_path, monkeypatch, edit):
    """The moves read all at once are what the line-by-line reader reads, and a file it
    refuses is refused with the same line and words: the fast path accepts nothing more."""
    path = tmp_path / "p.gcode"
    path.write_text(GCODE_EDITS[edit](exported["gcode"].read_text()))
    got, calls, at_once = {}, [], motionfile.gcode.moves_at_once
    for fast in (True, False):
        monkeypatch.setattr(motionfile.gcode, "moves_at_once",
                            (lambda *a: calls.append(at_once(*a)) or calls[-1]) if fast else (lambda *a: None))
        try:
            got[fast] = motionfile.read(path).pos
        except motionfile.MotionFileError as err:
            got[fast] = str(err)
    if isinstance(got[False], str):
        assert got[True] == got[False]
    else:
        assert np.array_equal(got[True], got[False])
    if edit == "as written":
        assert np.array_equal(got[True], exported["pos"]) and len(calls) == 1 and calls[0] is not None
    assert isinstance(got[True], str) == (edit in REFUSED)


PROFILE_EDITS = {
    "as written": None, "spaces": " 0.1 , 1.5,2,0.01", "quoted": '"0.1",1.5,2,0.01', "blank": "",
    "too big": "0.1,1e999,2,0.01", "nan": "0.1,nan,2,0.01", "three cells": "0.1,1.5,2", "five cells": "0.1,1,2,3,4",
    "signs and dots": "+0.1,.5,-2.,1E-2", "hex": "0.1,0x10,2,0.01", "underscore": "0.1,1_0,2,0.01",
    "trailing comma": "0.1,1.5,2,0.01,", "a tab": "0.1,\t1.5,2,0.01", "exponent": "0.1,1.5e+1,2e-3,0",
}


@pytest.mark.parametrize("edit", list(PROFILE_EDITS))
def test_the_profile_reader_reads_plain_lines_as_cell_by_cell(exported, tmp_path, edit):
    """Lines of plain numbers read by one match and a split are what the cell-by-cell
    reader reads; any other line is that reader's (the same values or the same refusal)."""
    from psr import profile as profile_mod

    lines = exported["prof"].read_text().split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("t_s,"))
    if PROFILE_EDITS[edit] is not None:
        lines[k + 2] = PROFILE_EDITS[edit]
    path = tmp_path / "p.csv"
    path.write_text("\n".join(lines))
    got, arrays = {}, {}
    for fast in (True, False):
        try:
            got[fast] = profile_mod.read_table(path, plain=fast)[2]
            _, _, numbers, values = profile_mod.read_table(path, arrays=True, plain=fast)
            arrays[fast] = (numbers.tolist(), values)
        except ProfileError as err:
            got[fast] = str(err)
    assert got[True] == got[False]
    if arrays:
        assert arrays[True][0] == arrays[False][0] and np.array_equal(arrays[True][1], arrays[False][1])
        assert arrays[True][0] == [n for n, _ in got[True]] and arrays[True][1].tolist() == [v for _, v in got[True]]
    if edit in ("as written", "signs and dots"):
        assert len(got[True]) == 301  # the 30 s sea at 10 Hz
        body = "\n".join(path.read_text().split("\n")[k + 1:-1])
        assert profile_mod.plain_body(body, 4, 10**6) is not None  # read all at once


@pytest.mark.parametrize("tick_hz", [10.0, 100.0, 1000.0, 64.0, 0.5, 0.001, 3.0, 7.0, 1 / 3, 999.9, 12.3456789])
def test_the_block_formatted_rows_are_the_per_tick_format(tick_hz):
    """The steps body, formatted a block at a time (integer microseconds where a tick is
    a whole number of them), has exactly the digits of one f-string per tick, near tick 0
    and near the largest file (5,000,000 ticks), for ticks that are and are not whole
    microseconds."""
    rng = np.random.default_rng(7)
    for first in (0, 4_990_000):
        pos = np.cumsum(rng.integers(-10**6, 10**6, (3000, 3)), axis=0)
        steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
        want = "".join(f"{k},{k / tick_hz:.6f},{s[0]},{s[1]},{s[2]},{p[0]},{p[1]},{p[2]}\n"
                       for k, s, p in zip(range(first, first + len(pos)), steps.tolist(), pos.tolist()))
        assert motionfile.steps.steps_rows(pos, steps, first, tick_hz) == want


def test_a_long_export_runs_in_bounded_memory(solver, exported, tmp_path, monkeypatch):
    """With small blocks, exporting 5 times the samples takes less than 5 times the
    memory: the series is checked a block at a time, the file formatted a block at a
    time, and the plan's forward solution freed before the read-back (psr export of a
    million samples took 1.1 GB before: over 900 bytes a tick)."""
    from psr.inverse import SeriesPath

    monkeypatch.setattr(safety, "BLOCK", 2048)
    monkeypatch.setattr(safety, "POSE_ALL_TICKS", 2048)
    monkeypatch.setattr(motionfile.steps, "BLOCK", 2048)
    monkeypatch.setattr(motionfile.steps, "TEXT_BLOCK", 2048)
    monkeypatch.setattr(SeriesPath, "CHECK_BLOCK", 2048)
    base = sea_then_tour(exported)
    # each copy of the tour joined to the next by a lead of 60 samples (as in the linear-time test)
    cycle = [np.concatenate([v, v[-1] + (v[0] - v[-1]) * np.sin(np.linspace(0, np.pi / 2, 60)) ** 2])
             for v in (base.roll_deg, base.pitch_deg, base.heave_m)]
    peaks = {}
    for n in (10_000, 50_000):
        cols = [np.tile(c, n // len(c) + 1)[:n] for c in cycle]
        profile = motion.Profile(np.arange(n) / 10, *cols, {"tick_hz": 10.0})
        tracemalloc.start()
        traj, report = export.export(solver, profile, tmp_path / f"e{n}.steps.csv")
        peaks[n] = tracemalloc.get_traced_memory()[1] / len(traj.t_s)
        tracemalloc.stop()
        assert report.ok and traj.poses is None and traj.commanded is None and traj.heights_m is None
    assert peaks[50_000] < 0.9 * peaks[10_000], peaks
    assert peaks[50_000] < 600, peaks  # 476 measured (the old export: 755, flat)


@pytest.mark.parametrize("where", ["block start", "block end", "after a block start", "none", "first sample"])
def test_the_series_check_in_blocks_finds_what_the_whole_check_finds(solver, exported, monkeypatch, where):
    """The forward check of a series a block at a time (the export's, poses not kept)
    names the same first failing sample as the check of the whole series, for a sample
    off its heave target at a block's first sample, its last, or inside (each block is
    checked with the sample before it, for the jump between them)."""
    series = inv.SeriesPath(solver)
    profile = sea_then_tour(exported)
    roll, pitch, heave = profile.roll_deg, profile.pitch_deg, profile.heave_m
    v, _ = series.solve(roll, pitch, heave)
    z = solver.rig.heave_to_z_r(heave)
    trusted = np.zeros(len(v), bool)
    block = 97
    at = {"block start": 3 * block, "block end": 3 * block - 1, "after a block start": 5 * block + 1,
          "first sample": 0, "none": None}[where]
    bad = v.copy()
    if at is not None:
        bad[at, 9:] += 0.05  # every slider 0.05 r high: the platform misses its heave target
    whole, pose = series.first_failure(bad, roll, pitch, z, trusted, keep_pose=True)
    monkeypatch.setattr(inv.SeriesPath, "CHECK_BLOCK", block)
    blocks, none = series.first_failure(bad, roll, pitch, z, trusted, keep_pose=False)
    assert (blocks, none) == (whole, None)
    assert whole == at and pose is not None


FILE_EDITS = {
    "CRLF": lambda text: text.replace("\n", "\r\n"),
    "no final newline": lambda text: text[:-1],
    "two final newlines": lambda text: text + "\n",
    "a comment after the body": lambda text: text + "# more: 1\n",
    "a header line after the column row": lambda text: text.replace("\n0.1", "\n# tick_hz: 10\n0.1", 1),
    "a BOM": lambda text: "\ufeff" + text,
    "only the header": lambda text: text[:text.index("t_s,")] + text[text.index("t_s,"):].split("\n")[0] + "\n",
    "a bad cell past the first block of lines": lambda text: _long_body(text, 70_000, "0.1,1e,2,0.01"),
    "an empty line past the first block": lambda text: _long_body(text, 70_000, ""),
    "70,000 plain lines": lambda text: _long_body(text, 70_000, None),
}


def _long_body(text: str, n: int, edit_at_66000):
    """The file's header and column row, then ``n`` plain lines; line 66,000 of the body
    replaced by ``edit_at_66000`` unless None."""
    head, body = text[:text.index("t_s,")], text[text.index("t_s,"):].split("\n")
    rows = [f"{k / 10:.1f},{k % 7 - 3},{(k % 5) / 4},{(k % 11) / 100}" for k in range(n)]
    if edit_at_66000 is not None:
        rows[66_000] = edit_at_66000
    return head + "\n".join([body[0], *rows]) + "\n"


@pytest.mark.parametrize("edit", list(FILE_EDITS))
def test_the_whole_file_fast_reader_is_the_line_by_line_reader(exported, tmp_path, edit):
    """A plain profile is read with its header found at the top and its body parsed a
    block of lines at a time; whatever the file's shape (line ends, its last line, lines
    after the body, a fault past the first block), the values, line numbers and refusals
    are the line-by-line reader's."""
    from psr import profile as profile_mod

    path = tmp_path / "p.csv"
    path.write_bytes(FILE_EDITS[edit](exported["prof"].read_text()).encode("utf-8"))
    got = {}
    for fast in (True, False):
        try:
            meta, header, numbers, values = profile_mod.read_table(path, arrays=True, plain=fast)
            got[fast] = (meta, header, numbers.tolist(), values.tolist())
        except ProfileError as err:
            got[fast] = str(err)
    assert got[True] == got[False]


@pytest.mark.parametrize("block", [97, 256])
def test_block_by_block_figures_are_the_whole_files_to_the_last_bit(solver, exported, block):
    """Every figure of every check (the worst value, its tick, the first failure), not only
    the report's rounded text: a block's window reaches as far as the widest stencil
    (the cubic spline's SPLINE_REACH + 2 ticks), so the torque margins at a block's first
    ticks are the whole file's too."""
    from dataclasses import asdict

    rig = solver.rig
    pos = exported["pos"]
    whole, *_ = safety.check_commanded(rig, safety.Commanded.from_positions(rig, pos), block=len(pos))
    blocks, *_ = safety.check_positions(rig, pos, block=block)
    assert [asdict(c) for c in blocks.checks] == [asdict(c) for c in whole.checks]
    cmd = safety.Commanded.from_positions(rig, pos)
    m = safety.BLOCK_MARGIN
    window = safety.Commanded.from_positions(rig, pos[block - m:2 * block])
    for name in ("spline_speed_mps", "spline_accel_mps2", "smooth_speed_mps", "smooth_accel_mps2"):
        np.testing.assert_array_equal(getattr(window, name)[m:block], getattr(cmd, name)[block:2 * block - m])


# -- the read-back: the file must hold exactly the ticks the plan checked --------------------

@pytest.mark.parametrize("fmt", ["steps", "gcode"])
def test_a_writer_that_moves_one_tick_is_caught_by_the_read_back(solver, exported, tmp_path, monkeypatch, fmt):
    """The read-back takes the plan's checks only for a file that reads back to exactly
    the ticks they measured: a writer that moves one tick of the lead-out far (a spike,
    a ball joint past its limit) writes nothing, and the file is checked again in full."""
    profile = motion.read_profile(exported["prof"])
    write = export.FORMATS[fmt]

    def moved(rig, pos, header):
        bad = np.array(pos)
        bad[len(bad) - 5] += 4000  # a jump of 4,000 steps and back: the spike check's
        return write(rig, bad, header)

    checked = []
    real = motionfile.checker.check_positions

    def counted(rig, pos, *args, **kwargs):
        checked.append(len(pos))
        return real(rig, pos, *args, **kwargs)

    monkeypatch.setitem(export.FORMATS, fmt, moved)
    monkeypatch.setattr(motionfile.checker, "check_positions", counted)
    out = tmp_path / ("x.steps.csv" if fmt == "steps" else "x.gcode")
    with pytest.raises(export.UnsafeProfile) as err:
        export.export(solver, profile, out, fmt=fmt)
    assert "spike" in str(err.value) and not out.exists() and list(tmp_path.iterdir()) == []
    assert checked, "the moved file was not checked again"


def test_the_read_back_of_an_exact_file_takes_the_plans_checks(solver, exported, tmp_path, monkeypatch):
    """A file that reads back to the checked ticks is not measured twice (a million ticks:
    2.3 of 12 CPU s), and its read-back report is the one psr check gives of the file."""
    profile = motion.read_profile(exported["prof"])
    checked = []
    real = motionfile.checker.check_positions
    monkeypatch.setattr(motionfile.checker, "check_positions",
                        lambda rig, pos, *a, **k: checked.append(1) or real(rig, pos, *a, **k))
    out = tmp_path / "x.steps.csv"
    _, report = export.export(solver, profile, out)
    assert report.ok and out.exists() and checked == []
    monkeypatch.setattr(motionfile.checker, "check_positions", real)
    v = motionfile.verify(out, solver.rig)
    ours = [c for c in report.checks if c.name not in ("reachable", "profile error")]
    assert [c.summary for c in v.report.checks[1:]] == [c.summary for c in ours]


# -- a long profile read at once: every cell as Python's float() reads it -------------------

def _float_reference(text: str, columns: int):
    """plain_body's answer one cell at a time: the values, or None where a cell is not a
    number float() reads, not finite, or a line has other than ``columns`` cells."""
    rows = []
    for line in text.split("\n"):
        cells = line.split(",")
        if len(cells) != columns:
            return None
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            return None
    values = np.array(rows)
    return values if np.all(np.isfinite(values)) else None


@pytest.fixture
def plain_reader(request, monkeypatch):
    """plain_body both ways: a short body through float() itself (None), a longer
    one through pandas' C reader (in blocks of request.param lines, joining each other)."""
    if request.param is not None:
        monkeypatch.setattr("psr.plain_numbers.PLAIN_BLOCK", request.param)
    return request.param


@pytest.mark.parametrize("plain_reader", [None, 4099], indirect=True)
def test_a_plain_body_reads_every_number_as_float_does(plain_reader):
    """Numbers as psr and other programs write them (repr, 1 to 17 significant digits,
    exponents, signs, leading zeros), each read bit for bit as float() reads it."""
    from psr.profile import plain_body

    rng = np.random.default_rng(7)
    x = rng.standard_normal(60_000) * 10.0 ** rng.integers(-12, 12, 60_000)
    cells = [repr(float(v)) for v in x[:20_000]]
    cells += [f"{v:.{p}g}" for v, p in zip(x[20_000:40_000], rng.integers(1, 18, 20_000))]
    cells += [f"{v:+.{p}e}".replace("e", "E" if p % 2 else "e") for v, p in zip(x[40_000:], rng.integers(0, 17, 20_000))]
    cells += ["007.50", "-0", "+.5", "5.", "1e-320", "2.2250738585072011e-308", "0.1000000000000000055511151231257827"]
    cells += ["0"] * (-len(cells) % 4)
    text = "\n".join(",".join(cells[k:k + 4]) for k in range(0, len(cells), 4))
    got, want = plain_body(text, 4, 10**6), _float_reference(text, 4)
    assert want is not None and got is not None
    assert got.tobytes() == want.tobytes()  # bit for bit, -0 included


@pytest.mark.parametrize("plain_reader", [None, 1], indirect=True)
@pytest.mark.parametrize("seed", range(6))
def test_a_plain_body_refuses_what_float_refuses(seed, plain_reader):
    """Cells drawn from the characters the plain reader lets through (digits . + - e E):
    plain_body reads exactly the bodies float() reads, to the bit, and gives None (the
    line-by-line reader, which names the line) for every other."""
    from psr.profile import plain_body

    rng = np.random.default_rng(seed)
    alphabet = np.array(list("0123456789.+-eE"))
    for _ in range(300):
        cells = ["".join(rng.choice(alphabet, rng.integers(0, 6))) if rng.random() < 0.3
                 else repr(float(rng.standard_normal())) for _ in range(8)]
        text = "\n".join([",".join(cells[:4]), ",".join(cells[4:])])
        got, want = plain_body(text, 4, 10), _float_reference(text, 4)
        assert (got is None) == (want is None), text
        if got is not None:
            assert got.tobytes() == want.tobytes(), text


@pytest.mark.parametrize("which", ["safe", "unsafe"])
def test_the_gcode_checks_block_by_block_are_the_whole_files(solver, exported, monkeypatch, which):
    """The G-code feed and acceleration checks (M203, M201) a block of ticks at a time give
    the whole file's checks: the same count over the limit, the same first tick and axis,
    the same closest case, with ticks over the limits at and beside the block joins."""
    from dataclasses import asdict

    from psr.motionfile import gcode

    mf = motionfile.read(exported["gcode"])
    if which == "unsafe":
        pos = np.array(mf.pos)
        for k in (96, 97, 193, 194, 388):  # at, after and before joins of 97-tick blocks
            pos[k:] += 3000 * (k % 3 + 1)
        mf.pos = pos
    whole = gcode.gcode_checks(mf, solver.rig)
    assert [asdict(c) for c in whole] == [asdict(c) for c in _gcode_checks_reference(mf, solver.rig)]
    assert all(c.ok for c in whole) == (which == "safe")
    for block in (97, 256):
        monkeypatch.setattr(gcode, "CHECK_BLOCK", block)
        assert [asdict(c) for c in gcode.gcode_checks(mf, solver.rig)] == [asdict(c) for c in whole]


def _gcode_checks_reference(mf, rig):
    """The G-code feed and acceleration checks over the whole file at once (as
    psr.motionfile.gcode.gcode_checks measured them before it went block by block)."""
    settings, pos = mf.gcode_settings, mf.pos
    dt = 1.0 / rig.tick_hz
    m203 = np.array([settings["M203"][a] for a in "XYZ"])
    m201 = np.array([settings["M201"][a] for a in "XYZ"])
    per_mm = rig.steps_per_m / 1000
    speed = np.diff(pos, axis=0, prepend=pos[:1]) / per_mm / dt
    after = np.concatenate([speed[1:], np.zeros((1, 3))])
    accel = np.abs(after - speed) / dt
    t = np.arange(len(pos)) * dt
    out = []
    for name, values, limit, unit in (("G-code feed", np.abs(speed), m203, "mm/s"),
                                      ("G-code accel", accel, m201, "mm/s^2")):
        excess = values - limit
        bad = np.argwhere(excess > 1e-9 * limit)
        if bad.size:
            k, i = bad[0]
            out.append(safety.Check(name, False, f"{len(bad)} ticks x axes over {name.split()[1]} limit",
                                    f"tick {k} (t = {t[k]:.2f} s file time), axis {'XYZ'[i]}: {values[k, i]:.6g} "
                                    f"{unit}, limit {limit[i]:g} (M{'203' if 'feed' in name else '201'})"))
        else:
            k, i = np.unravel_index(np.argmax(values - limit), values.shape)
            out.append(safety.Check(name, True, f"closest {values[k, i]:.6g} {unit} (axis {'XYZ'[i]}, tick {k}); "
                                                f"limit {limit[i]:g}"))
    return out
