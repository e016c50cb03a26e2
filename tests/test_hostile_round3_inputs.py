"""Third hostile review, inputs (issue 22, items 7, 8, 9, 11 and the messages): every
attack below was a silent wrong answer, a hang, a crash or a traceback before its fix.

In-process cases run ``psr.cli.main`` and assert one line ``psr <command>: ...`` on
stderr naming what is at fault, the exit status, and nothing written; the signal, cache
and compiler cases run a real process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from psr import motion
from psr.cli import main

from conftest import SMALL_RIG_CONFIG

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
GOOD = "t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 10:g},{k % 3},0,0\n" for k in range(20))


@pytest.fixture(scope="module")
def shared(tmp_path_factory, solver):
    d = tmp_path_factory.mktemp("shared3")
    (d / "small.yaml").write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    solver.table.save(d / "table.npz")
    (d / "good.profile.csv").write_text(GOOD)
    return d


def listing(d: Path) -> dict:
    return {str(p): (p.stat().st_size, p.stat().st_mtime_ns) for p in d.rglob("*")}


def one_line(argv, capsys, status: int = 1) -> str:
    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == status, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err.strip()


def imported(src: Path, out: Path, shared, *extra) -> list[str]:
    return ["profile", "import", src, "--out", out, "--config", shared / "small.yaml", "--table",
            shared / "table.npz", *extra]


# -- item 7: profile import ---------------------------------------------------------

@pytest.mark.parametrize("units, header, scale", [
    ('{"roll": "rad"}', "t_s,roll,pitch_deg,heave_m", 180 / np.pi),
    ('{"t": "ms"}', "time,roll_deg,pitch_deg,heave_m", 1.0),
])
def test_an_imported_profile_is_read_back(units, header, scale, shared, tmp_path, capsys):
    """The source's '# units:' line described the source's columns; beside the written
    t_s / roll_deg it contradicted them, and psr refused its own file."""
    times = [0, 100, 200, 300] if "ms" in units else [0, 0.1, 0.2, 0.3]
    rows = "".join(f"{t},{0.01 * (k % 2)},0,0\n" for k, t in enumerate(times))
    src = tmp_path / "src.csv"
    src.write_text(f"# units: {units}\n{header}\n{rows}")
    assert main([str(a) for a in imported(src, tmp_path / "out.csv", shared)]) == 0, capsys.readouterr().err
    back = motion.read_profile(tmp_path / "out.csv")
    assert np.allclose(back.t_s, [0, 0.1, 0.2, 0.3])
    assert np.allclose(back.roll_deg, [0, 0.01 * scale, 0, 0.01 * scale])
    assert "units" not in back.meta and back.meta["source_units"] == yaml.safe_load(units)
    capsys.readouterr()
    assert main(["check", str(tmp_path / "out.csv"), "--config", str(shared / "small.yaml"), "--table",
                 str(shared / "table.npz")]) == 0, capsys.readouterr().err


def test_an_import_written_before_the_fix_is_read(tmp_path):
    """psr wrote the source's '# units:' beside its own roll_deg: its files stay readable."""
    old = tmp_path / "old.csv"
    old.write_text('# format: "psr-profile/1"\n# generator: "import"\n# tick_hz: 10.0\n# units: {"roll": "rad"}\n'
                   "t_s,roll_deg,pitch_deg,heave_m\n0,0.57,0,0\n0.1,1.15,0,0\n")
    assert np.allclose(motion.read_profile(old).roll_deg, [0.57, 1.15])


def test_z_is_not_heave(tmp_path):
    """docs/motion.md names heave_m, heave_mm, heave_cm: a column z_m (an absolute height
    exported by some tool) is no alias, so heave is missing."""
    src = tmp_path / "z.csv"
    src.write_text("t_s,roll_deg,pitch_deg,z_m\n0,0,0,1.13\n0.1,0,0,1.14\n")
    with pytest.raises(motion.ProfileError, match="missing column for heave"):
        motion.import_profile(src)


def test_an_absolute_height_is_refused_as_heave(tmp_path):
    src = tmp_path / "abs.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n"
                   + "".join(f"{k / 10:g},0,0,{1.13 + 0.02 * np.sin(k):.4f}\n" for k in range(30)))
    with pytest.raises(motion.ProfileError, match=r"abs.csv: column 'heave_m'.*mean 1\.13 m.*relative"):
        motion.import_profile(src)


def test_a_heave_about_zero_is_kept(tmp_path):
    src = tmp_path / "rel.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n"
                   + "".join(f"{k / 10:g},0,0,{0.05 * np.sin(k):.4f}\n" for k in range(30)))
    p = motion.import_profile(src)
    assert np.allclose(p.heave_m, [round(0.05 * np.sin(k), 4) for k in range(30)])


def test_an_extra_column_is_kept(tmp_path):
    src = tmp_path / "rate.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m,roll_rate_deg_s\n0,0,0,0,1.5\n0.1,0.1,0,0,2.5\n")
    p = motion.import_profile(src)
    assert list(p.extra) == ["roll_rate_deg_s"] and np.allclose(p.extra["roll_rate_deg_s"], [1.5, 2.5])
    assert np.allclose(p.roll_deg, [0, 0.1])


def test_an_unknown_unit_is_still_named_when_the_quantity_is_missing(tmp_path):
    src = tmp_path / "deg.csv"
    src.write_text("t_s,roll_degrees,pitch_deg,heave_m\n0,0,0,0\n0.1,0,0,0\n")
    with pytest.raises(motion.ProfileError, match="missing column for roll.*'roll_degrees'.*unknown unit"):
        motion.import_profile(src)


def test_cr_only_line_ends_name_the_file_and_line(shared, tmp_path, capsys):
    src = tmp_path / "mac.csv"
    src.write_bytes(b"t_s,roll_deg,pitch_deg,heave_m\r0,0,0,0\r0.1,0,0,0\r")
    line = one_line(imported(src, tmp_path / "o.csv", shared), capsys)
    assert "mac.csv, line 1" in line and "carriage return" in line, line
    assert not (tmp_path / "o.csv").exists()


# -- item 8 ---------------------------------------------------------------------------

def inverse(shared, *extra) -> list:
    return ["inverse", "--roll", "0", "--pitch", "0", "--config", shared / "small.yaml", *extra]


@pytest.mark.parametrize("name", ["newdir/", "adir"])
def test_a_table_path_naming_a_directory_is_refused_before_any_work(name, shared, tmp_path, capsys, monkeypatch):
    """``--table newdir/`` built the table and wrote it as a file named newdir."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir").mkdir()
    before = listing(tmp_path)
    start = time.perf_counter()
    line = one_line(inverse(shared, "--table", name), capsys)
    assert time.perf_counter() - start < 10  # refused, not built first
    assert name.rstrip("/") in line and "directory" in line, line
    assert listing(tmp_path) == before


def test_a_symlink_to_a_table_is_followed(shared, tmp_path, capsys):
    link = tmp_path / "link.npz"
    link.symlink_to(shared / "table.npz")
    assert main([str(a) for a in inverse(shared, "--table", link, "--json")]) == 0, capsys.readouterr().err
    assert link.is_symlink()


def table_iii_config(d: Path) -> Path:
    cfg = dict(SMALL_RIG_CONFIG, rig={**SMALL_RIG_CONFIG["rig"], "design": "table_iii"})
    (d / "t3.yaml").write_text(yaml.safe_dump(cfg))
    return d / "t3.yaml"


TOP6 = "table,rank,l,d,gamma_deg\nII,1,1.0,1.1,\nIII,1,0.975,1.15,30\n"


def test_two_table_iii_rank_1_rows_are_refused(shared, tmp_path, capsys):
    (tmp_path / "top6.csv").write_text(TOP6 + "III,1,1.0,1.2,25\n")
    line = one_line(["inverse", "--roll", "0", "--pitch", "0", "--config", table_iii_config(tmp_path),
                     "--table", shared / "table.npz", "--top6", tmp_path / "top6.csv"], capsys)
    assert "top6.csv" in line and "rank 1" in line and "2 rows" in line, line


@pytest.mark.parametrize("kind", ["fifo", "directory"])
@pytest.mark.parametrize("command", ["inverse", "size"])
def test_top6_naming_a_fifo_or_directory(kind, command, shared, tmp_path, capsys):
    """``--top6 FIFO`` blocked forever (inverse, size); a directory was called missing."""
    top6 = tmp_path / "top6"
    os.mkfifo(top6) if kind == "fifo" else top6.mkdir()
    cfg = table_iii_config(tmp_path)
    argv = (["inverse", "--roll", "0", "--pitch", "0", "--config", cfg, "--table", shared / "table.npz"]
            if command == "inverse" else
            ["size", "--sea-state", "2", "--payload-kg", "5", "--out", tmp_path / "sized", "--config", cfg])
    # a process with a timeout: the attack is that the read blocks forever
    run = subprocess.run([PYTHON, "-m", "psr", *map(str, argv), "--top6", str(top6)], capture_output=True,
                         text=True, timeout=120, cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.returncode == 1, run.stderr
    assert len(run.stderr.splitlines()) == 1 and "Traceback" not in run.stderr, run.stderr
    line = run.stderr.strip()
    assert str(top6) in line, line
    assert ("is a directory" if kind == "directory" else "not a regular file") in line, line
    assert "missing" not in line


def test_a_motionless_profile_is_not_compared(shared, tmp_path, capsys):
    """Its mirror (a motionless IMU log) is refused; this gave correlation 0.000, exit 0."""
    still = tmp_path / "still.csv"
    still.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 10:g},1,2,0\n" for k in range(30)))
    imu = tmp_path / "imu.csv"
    imu.write_text("t_s,roll_deg,pitch_deg\n" + "".join(f"{k / 10:g},{np.sin(k):.3f},0\n" for k in range(30)))
    line = one_line(["compare-imu", "--profile", still, "--imu", imu], capsys)
    assert "--profile" in line and "does not move" in line, line


def test_an_empty_plot_name_is_a_usage_error(shared, capsys):
    line = one_line(["compare-imu", "--profile", shared / "good.profile.csv", "--imu", shared / "good.profile.csv",
                     "--plot", ""], capsys, status=2)
    assert "--plot" in line, line


@pytest.mark.parametrize("rig_keys, key", [
    ({"rail_radius_m": 1e-300}, "rig.rail_radius_m"),
    ({"arm_length_r": 1e308}, "rig.arm_length_r"),
    ({"platform_edge_r": 1e308}, "rig.platform_edge_r"),
    ({"rail_travel_r": [0, 1e308]}, "rig.rail_travel_r"),
])
def test_absurd_rig_lengths_are_refused_by_the_schema(rig_keys, key, shared, tmp_path, capsys):
    """1e-300 m was accepted (inverse printed 0.000000 m); 1e308 an internal error."""
    cfg = {"rig": {**SMALL_RIG_CONFIG["rig"], **rig_keys}}
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(cfg))
    line = one_line(["inverse", "--roll", "0", "--pitch", "0", "--config", tmp_path / "bad.yaml"], capsys)
    assert key in line and "must be" in line, line


def test_too_coarse_convergence_grids_are_refused():
    from psr import config

    with pytest.raises(config.ConfigError, match=r"refine.convergence_heights"):
        config.validate({"refine": {"convergence_heights": [2, 3, 4]}}, "mine")
    from psr import refine

    study = config.study_from_dict({}, "defaults")
    with pytest.raises(ValueError, match=r"convergence heights: each must be an integer >= 20, got 2"):
        refine.convergence(study, refine.convergence_designs(__import__("pandas").DataFrame(
            columns=["table", "rank", "l", "d", "gamma_deg"])), [2, 3, 4])


def explorer_table(**changes):
    import pandas as pd

    row = {"l": 1.0, "d": 1.1, "has_home_pose": True, "pieces": 1, "polygon_area_deg2": 100.0,
           "bj_area_deg2": 80.0, "bj_gamma_deg": 30.0, "rank_ii": 1, "rank_iii": 2}
    return pd.DataFrame([row, {**row, "d": 1.2, **changes}])


@pytest.mark.parametrize("changes, column", [
    ({"bj_gamma_deg": 1000.0}, "bj_gamma_deg"), ({"bj_gamma_deg": -5.0}, "bj_gamma_deg"),
    ({"rank_ii": 2.7}, "rank_ii"), ({"rank_iii": 0}, "rank_iii"), ({"pieces": 1e30}, "pieces"),
    ({"polygon_area_deg2": -1.0}, "polygon_area_deg2"),
])
def test_the_explorer_checks_its_columns_ranges(changes, column):
    from psr import explorer

    explorer.check_table(explorer_table(), "study.csv")  # the good one passes
    with pytest.raises(explorer.ExplorerError, match=rf"study.csv, row 3: column {column} must be"):
        explorer.check_table(explorer_table(**changes), "study.csv")


# -- messages -----------------------------------------------------------------------

@pytest.mark.parametrize("value", ["-inf", "-nan", "-Infinity"])
def test_a_negative_word_is_a_value_not_an_option(value, capsys):
    line = one_line(["forward", "--l", "1", "--d", "1", "--heights", value, "2", "2.5"], capsys, status=2)
    assert "argument --heights: must be a finite number" in line and "expected 3" not in line, line


def test_a_negative_exponent_number_is_a_value(capsys):
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "-1e-3", "2", "2.5", "--json"]) in (0, 1)
    assert "expected 3 arguments" not in capsys.readouterr().err


# -- item 9: signals, the cached library, names, readers ---------------------------

def entry_script(d: Path) -> Path:
    """The ``psr`` script pip writes for pyproject.toml's entry point."""
    import tomllib

    target = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]["psr"]
    module, func = target.split(":")
    script = d / "psr"
    script.write_text(f"import sys\nfrom {module} import {func}\nif __name__ == '__main__':\n    sys.exit({func}())\n")
    return script


@pytest.mark.parametrize("how", ["-m", "script"])
@pytest.mark.parametrize("delay_s", [0.0, 0.15])
def test_ctrl_c_while_the_libraries_load_is_one_line(how, delay_s, tmp_path):
    """SIGINT in the first 0.3 s printed an 8-line KeyboardInterrupt traceback (exit -2)."""
    start = ["-m", "psr"] if how == "-m" else [str(entry_script(tmp_path))]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # a workspace of 2000 heights takes seconds: the signal always comes before it ends
    proc = subprocess.Popen([PYTHON, *start, "workspace", "--l", "1", "--d", "1", "--n", "2000"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    # From the moment numpy's C core is mapped (psr imports it after its handler is in:
    # earlier the interpreter itself is starting, which no program can make quiet), then
    # the delay: the signal lands while the libraries load, however loaded the machine is.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if "_multiarray_umath" in Path(f"/proc/{proc.pid}/maps").read_text():
                break
        except OSError:
            break  # no /proc: fall back to the delay alone
        time.sleep(0.005)
    time.sleep(delay_s)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert len(err.splitlines()) == 1 and "interrupted" in err and "Traceback" not in err, err


def test_importing_psr_leaves_ctrl_c_alone():
    """Only the command takes over SIGINT early: a program importing psr keeps its own."""
    run = subprocess.run([PYTHON, "-c", "import signal, psr; print(signal.getsignal(signal.SIGINT).__name__)"],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=60)
    assert run.stdout.strip() == "default_int_handler", run.stderr


@pytest.fixture(scope="module")
def built():
    """One real build of the compiled solver: (file name, bytes)."""
    from psr import compiled

    cc = compiled.compiler()
    if cc is None:
        pytest.skip("no C compiler")
    src = compiled.source()
    return f"psr_forward_{compiled.cache_key(src, cc)}.so", compiled.compile_library(cc, src)


FORWARD = ["-m", "psr", "forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]


def run_forward(cache: Path, **env) -> subprocess.CompletedProcess:
    return subprocess.run([PYTHON, *FORWARD], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(ROOT), "PSR_CACHE_DIR": str(cache), **env})


@pytest.mark.parametrize("keep", [0.5, -200], ids=["half", "tail-cut"])
def test_a_truncated_library_with_a_matching_record_is_rebuilt(keep, built, tmp_path):
    """Its record rewritten to match: psr forward died of SIGBUS with no message."""
    import hashlib
    import json

    name, data = built
    cut = data[: int(len(data) * keep)] if keep > 0 else data[:keep]
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    (cache / name).write_bytes(cut)
    (cache / f"{name}.sha256").write_text(f"{hashlib.sha256(cut).hexdigest()}  {name}\n")
    run = run_forward(cache)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["roll_deg"] == pytest.approx(14.588, abs=1e-3)
    assert (cache / name).read_bytes() == data or len((cache / name).read_bytes()) > len(cut)
    # the cache's note is one line of psr's, not a Python warning with its source line
    assert run.stderr.startswith("psr: warning: ") and len(run.stderr.splitlines()) == 1, run.stderr
    assert "is truncated" in run.stderr and "rebuilt" in run.stderr, run.stderr


def test_elf_check_passes_a_whole_library(built):
    from psr import cache as library_cache

    assert library_cache.elf_problem(built[1]) is None
    assert "not an ELF" in library_cache.elf_problem(b"#!/bin/sh\n" * 10)


# -- item 11: a compiler that never returns --------------------------------------------

def test_a_hanging_compiler_is_stopped_and_psr_falls_back(tmp_path):
    """A CC that never returned blocked psr forward forever and was left orphaned."""
    import json

    pidfile = tmp_path / "child.pid"
    cc = tmp_path / "hangcc"
    cc.write_text(f"#!/bin/sh\nsleep 1000 &\necho $! > {pidfile}\nsleep 1000\n")
    cc.chmod(0o755)
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    start = time.perf_counter()
    run = run_forward(cache, CC=str(cc), PSR_CC_TIMEOUT_S="2")
    elapsed = time.perf_counter() - start
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["roll_deg"] == pytest.approx(14.588, abs=1e-3)  # the numpy path
    assert elapsed < 60
    assert len(run.stderr.splitlines()) == 1 and "did not finish within 2 s" in run.stderr, run.stderr
    assert run.stderr.startswith("psr: warning: ") and "numpy" in run.stderr
    child = int(pidfile.read_text())
    for _ in range(50):  # the compiler's own child went with its group
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(child, signal.SIGKILL)
        pytest.fail("the compiler's child process was left running")


def test_the_cache_key_is_unchanged():
    """The timeout is no part of the key: caches built before it are still used."""
    from psr import compiled

    assert compiled.cache_key("src", "/usr/bin/cc") == __import__("hashlib").sha256(
        ("src" + "/usr/bin/cc" + sys.platform).encode()).hexdigest()[:16]


def test_a_profile_name_too_long_for_a_file_name_is_refused():
    """250 letters passed validation; Snakemake then failed with "File name too long"."""
    from psr import config

    config.validate({"profiles": {"a" * 100: {"generator": "validation"}}}, "mine")  # the longest allowed
    with pytest.raises(config.ConfigError, match=r"is not a safe file name \(.*at most 100"):
        config.validate({"profiles": {"a" * 250: {"generator": "validation"}}}, "mine")


def test_psr_size_refuses_a_name_too_long(shared, tmp_path, capsys):
    line = one_line(["size", "--sea-state", "2", "--payload-kg", "5", "--name", "n" * 250, "--out", tmp_path / "o",
                     "--config", shared / "small.yaml"], capsys, status=2)
    assert "--name" in line and "at most 100" in line, line


@pytest.mark.parametrize("kind", ["fifo", "directory"])
def test_the_explorer_and_summary_readers_refuse_fifos_and_directories(kind, tmp_path):
    from psr import explorer, files, study, summary

    path = tmp_path / "table.csv"
    os.mkfifo(path) if kind == "fifo" else path.mkdir()
    # each would block on the FIFO: a thread keeps the test from hanging if one does
    import concurrent.futures

    def attempts():
        with pytest.raises(explorer.ExplorerError, match="not a study table"):
            explorer.read_study_table(path)
        with pytest.raises(files.FileError, match="table.csv: cannot read"):
            study.read_sweep_tables([path])
        with pytest.raises(files.FileError, match="table.csv: cannot read"):
            summary.table_lines(path)

    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        future = pool.submit(attempts)
        try:
            future.result(timeout=30)
        except concurrent.futures.TimeoutError:
            if kind == "fifo":  # unblock the reader so the pool can end
                fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
                os.close(fd)
            pytest.fail("a reader blocked on the FIFO")
